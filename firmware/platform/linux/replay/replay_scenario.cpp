#include "firmware/platform/linux/replay/replay_scenario.hpp"

#include <fstream>
#include <memory>
#include <sstream>
#include <type_traits>
#include <utility>

#include "common/config/reference_csv.hpp"
#include "common/host/output_files.hpp"
#include "common/model/fields.hpp"
#include "common/protocol/messages.hpp"

namespace hil::replay {
namespace {

using host::Json;
using Side = config::ControllerSide;

// The error of one key ("" while fine).
struct KeyError {
  std::string key, reason;
  [[nodiscard]] bool ok() const { return reason.empty(); }
};

template <typename T>
KeyError StructFromJson(const Json& j, T& s, const std::string& key);

template <typename E>
KeyError EnumFromJson(const Json& j, E& e, const std::string& key) {
  if (j.is_string()) {
    for (const auto& n : fields::EnumTable<E>::kNames) {
      if (j.get<std::string>() == n.key) {
        e = n.value;
        return {};
      }
    }
  }
  return {key, "not one of the names of this setting: " + j.dump()};
}

// The inverse of scenario.json's writer (hil_plant/run/field_json.hpp): the
// same branches, the same order.
template <typename M>
KeyError MemberFromJson(const Json& j, M& m, const fields::Info& info, const std::string& key) {
  if constexpr (std::is_enum_v<M>) {
    return EnumFromJson(j, m, key);
  } else if constexpr (std::is_same_v<M, bool>) {
    if (!j.is_boolean()) return {key, "not true or false: " + j.dump()};
    m = j.get<bool>();
    return {};
  } else if constexpr (fields::kHasFields<M>) {
    return StructFromJson(j, m, key);
  } else if constexpr (fields::kIsArray<M> || fields::kIsVector<M>) {
    if (!j.is_array() || j.size() != fields::SizeOf<M>()) {
      return {key, "not an array of " + std::to_string(fields::SizeOf<M>())};
    }
    for (std::size_t i = 0; i < fields::SizeOf<M>(); ++i) {
      KeyError e =
          MemberFromJson(j[i], fields::At(m, i), info, key + "[" + std::to_string(i) + "]");
      if (!e.ok()) return e;
    }
    return {};
  } else if constexpr (std::is_integral_v<M>) {
    if (!j.is_number_integer()) return {key, "not an integer: " + j.dump()};
    const auto v = j.get<int64_t>();
    if (!info.range.Contains(static_cast<double>(v))) return {key, "out of range: " + j.dump()};
    m = static_cast<M>(v);
    return {};
  } else {
    if (!j.is_number()) return {key, "not a finite number: " + j.dump()};
    const double v = j.get<double>();
    // A member read only for another selector keeps whatever default it has.
    if (info.presence != fields::Presence::kParent && info.when == nullptr &&
        !info.range.Contains(v)) {
      return {key, "out of range: " + j.dump()};
    }
    m = static_cast<M>(v);
    return {};
  }
}

template <typename T>
KeyError StructFromJson(const Json& j, T& s, const std::string& key) {
  if (!j.is_object()) return {key, "not an object"};
  KeyError err;
  T::Fields(
      [&](const fields::Info& f, auto& m) {
        if (!err.ok()) return;
        const std::string k = key + "." + f.name;
        const auto it = j.find(f.name);
        err = it == j.end() ? KeyError{k, "missing"} : MemberFromJson(*it, m, f, k);
      },
      s);
  return err;
}

KeyError LawFromJson(const Json& law, Side& c) {
  if (!law.is_object()) return {"controller", "not an object"};
  if (KeyError e = EnumFromJson(law.value("kind", Json()), c.kind, "controller.kind"); !e.ok()) {
    return e;
  }
  const char* kind = control::ToString(c.kind);
  const Json& gains = law.contains(kind) ? law[kind] : Json();
  const std::string key = std::string("controller.") + kind;
  KeyError e;
  switch (c.kind) {
    case control::ControllerKind::kSpsd:
      e = StructFromJson(gains, c.spsd, key);
      break;
    case control::ControllerKind::kZ00:
      e = StructFromJson(gains, c.z00, key);
      break;
    case control::ControllerKind::kPd:
      e = StructFromJson(gains, c.pd, key);
      break;
  }
  if (!e.ok()) return e;
  e = EnumFromJson(law.value("latency_compensation", Json()), c.compensation,
                   "controller.latency_compensation");
  if (!e.ok()) return e;
  const Json& l = law.value("latency_compensation_s", Json());
  if (!l.is_number() || l.get<double>() < 0 || l.get<double>() > 0.01) {
    return {"controller.latency_compensation_s", "not a latency in [0, 0.01] s: " + l.dump()};
  }
  c.compensation_latency_s = l.get<double>();
  return {};
}

// shape = "table": the rows from the CSV scenario.json names (absolute; the
// recorded run validated it, so any row step up to the loader's 10 s passes).
KeyError TableFromJson(const Json& reference, Side& c) {
  if (c.reference.shape != model::ReferenceShape::kTable) return {};
  const Json& file = reference.value("table_file", Json());
  if (!file.is_string()) return {"reference.table_file", "not a string: " + file.dump()};
  auto data = std::make_shared<config::ReferenceTableData>();
  const double max_abs_rad =
      static_cast<double>(protocol::kPositionRawMax) / protocol::kPositionScale;
  if (auto why = config::ReadReferenceCsv(file.get<std::string>(), 10.0, max_abs_rad, data.get())) {
    return {"reference.table_file", *why};
  }
  c.reference.table = data->View();
  c.reference_table = std::move(data);
  return {};
}

KeyError SideFromJson(const Json& j, Side& c) {
  if (!j.is_object()) return {"", "not a JSON object"};
  const Json& name = j.value("scenario", Json());
  if (!name.is_string()) return {"scenario", "not a string"};
  c.name = name.get<std::string>();
  if (KeyError e = LawFromJson(j.value("controller", Json()), c); !e.ok()) return e;
  if (KeyError e = StructFromJson(j.value("reference", Json()), c.reference, "reference");
      !e.ok()) {
    return e;
  }
  if (KeyError e = TableFromJson(j.value("reference", Json()), c); !e.ok()) return e;
  if (KeyError e = StructFromJson(j.value("run", Json()), c.run, "run"); !e.ok()) return e;
  return StructFromJson(j.value("e2e", Json()), c.e2e, "e2e");
}

config::Loaded<Side> Fail(const std::string& file, const std::string& key,
                          const std::string& reason) {
  config::ConfigError e;
  e.file = file;
  e.key = key;
  e.reason = reason;
  return config::Loaded<Side>::Fail(e);
}

}  // namespace

config::Loaded<Side> ControllerSideFromJson(const std::string& text, const std::string& file) {
  const Json j = Json::parse(text, nullptr, false);
  if (j.is_discarded()) return Fail(file, "", "not valid JSON");
  Side c;
  if (const KeyError e = SideFromJson(j, c); !e.ok()) return Fail(file, e.key, e.reason);
  if (auto e = config::CheckRun(c.run, file)) return config::Loaded<Side>::Fail(*e);
  return config::Loaded<Side>::Ok(c);
}

config::Loaded<Side> LoadReplayScenario(const std::string& path) {
  const bool json = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  if (!json) return config::LoadControllerSide(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) return Fail(path, "", "cannot read the scenario");
  std::ostringstream text;
  text << in.rdbuf();
  return ControllerSideFromJson(text.str(), path);
}

}  // namespace hil::replay
