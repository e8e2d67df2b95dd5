// The field lists (common/model/fields.hpp) drive every consumer: a copy of
// PdConfig with one extra gain, added in its list only, is read from TOML,
// range-checked, copied by Cast, written to JSON and to the MCU header text,
// and listed in the key reference. Every key of every scenario file under
// scenarios/ (the sweep specs aside: their own format) is a listed key, and
// docs/scenario_keys.md is the reference the lists generate. A non-finite
// tracking error is a failed run.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/config/field_reader.hpp"
#include "common/config/key_reference.hpp"
#include "common/config/toml_reader.hpp"
#include "common/control/pd_controller.hpp"
#include "hil_plant/mcu_header/header_fields.hpp"
#include "hil_plant/run/field_json.hpp"
#include "hil_plant/run/run_output.hpp"
#include "tests/support/temp_dir.hpp"

#ifndef HIL_SOURCE_DIR
#error "HIL_SOURCE_DIR must be defined by CMake"
#endif

namespace hil::config {
namespace {

namespace fs = std::filesystem;

// PdConfig plus one gain, added in one place: its field list.
template <typename S>
struct PdPlusConfig : control::PdConfig<S> {
  S k3 = math::FromDouble<S>(0.0);

  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    control::PdConfig<S>::Fields(v, s...);
    v(fields::Required("k3", "1/rad", fields::Range::Closed(0.0, 10.0), "the extra gain"), s.k3...);
  }
  template <typename To>
  [[nodiscard]] PdPlusConfig<To> Cast() const {
    return fields::CastFields<PdPlusConfig<To>>(*this);
  }
};

// `text` read as a PdPlusConfig; the first error in *error.
PdPlusConfig<double> ReadPdPlus(const std::string& text, std::string* error) {
  toml::parse_result parsed = toml::parse(text);
  EXPECT_TRUE(parsed) << "bad test TOML";
  PdPlusConfig<double> c{};
  FirstError errors("test.toml");
  Table t(&errors, "controller.pd", &parsed.table());
  ReadFields(t, c);
  t.RejectUnknown();
  *error = errors.error() ? errors.error()->key + ": " + errors.error()->reason : "";
  return c;
}

constexpr char kPdPlus[] = R"(k1 = 10.0
k2 = 2.0
k3 = 2.5
sigma1 = { shape = "tanh", bound = 5.0 }
sigma2 = { shape = "linear_tanh", bound = 3.0, knee = 0.25 }
theta_nominal = [1.0, 2.0, 3.0, 4.0]
)";

TEST(FieldList, AnAddedGainReachesTheReaderAndItsRange) {
  std::string error;
  const PdPlusConfig<double> c = ReadPdPlus(kPdPlus, &error);
  EXPECT_EQ(error, "");
  EXPECT_EQ(c.k3, 2.5);
  EXPECT_EQ(c.k1, 10.0);
  EXPECT_EQ(c.sigma2.shape, control::SaturationShape::kLinearTanh);
  EXPECT_EQ(c.sigma2.knee, 0.25);
  EXPECT_EQ(c.theta_nominal(3), 4.0);

  std::string missing;
  (void)ReadPdPlus("k1 = 10.0\nk2 = 2.0\nsigma1 = { bound = 5.0 }\nsigma2 = { bound = 3.0 }\n",
                   &missing);
  EXPECT_EQ(missing, "controller.pd.k3: missing (required)");
  std::string outside;
  std::string text = kPdPlus;
  text.replace(text.find("k3 = 2.5"), 8, "k3 = 20.0");
  (void)ReadPdPlus(text, &outside);
  EXPECT_EQ(outside, "controller.pd.k3: must be in [0, 10] (got 20)");
  std::string tanh_knee;
  text = kPdPlus;
  text.replace(text.find("bound = 5.0 }"), 13, "bound = 5.0, knee = 0.5 }");
  (void)ReadPdPlus(text, &tanh_knee);
  EXPECT_EQ(tanh_knee, "controller.pd.sigma1.knee: only meaningful for shape = \"linear_tanh\"");
}

TEST(FieldList, AnAddedGainReachesCastJsonHeaderAndKeys) {
  std::string error;
  const PdPlusConfig<double> c = ReadPdPlus(kPdPlus, &error);
  ASSERT_EQ(error, "");
  EXPECT_EQ(c.Cast<float>().k3, 2.5f);
  EXPECT_EQ(c.Cast<float>().sigma2.knee, 0.25f);

  const host::Json j = plant::FieldsJson(c);
  EXPECT_EQ(j.at("k3").get<double>(), 2.5);
  EXPECT_EQ(j.at("sigma2").at("shape").get<std::string>(), "linear_tanh");

  std::string header;
  mcu_header::AppendAssignments(&header, "pd", c);
  EXPECT_NE(header.find("  c.pd.k3 = 2.5;\n"), std::string::npos) << header;
  EXPECT_NE(header.find("  c.pd.sigma2.shape = control::SaturationShape::kLinearTanh;\n"),
            std::string::npos)
      << header;
  EXPECT_NE(header.find("  c.pd.theta_nominal(3) = 4.0;\n"), std::string::npos) << header;

  std::vector<KeyRow> rows;
  AppendKeys(&rows, "controller.pd", PdPlusConfig<double>{});
  bool listed = false;
  for (const KeyRow& r : rows) {
    if (r.key == "controller.pd.k3") {
      listed = true;
      EXPECT_EQ(r.unit, "1/rad");
      EXPECT_EQ(r.range, "in [0, 10]");
      EXPECT_EQ(r.initial, "required");
      EXPECT_EQ(r.doc, "the extra gain");
    }
  }
  EXPECT_TRUE(listed);
}

// Every key path of `t` (tables too; array-of-table entries as "name[]").
void CollectKeys(const toml::table& t, const std::string& prefix, std::vector<std::string>* out) {
  for (const auto& [key, node] : t) {
    const std::string path =
        prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    out->push_back(path);
    if (const toml::table* sub = node.as_table()) CollectKeys(*sub, path, out);
    if (const toml::array* a = node.as_array()) {
      for (const toml::node& e : *a) {
        if (const toml::table* entry = e.as_table()) CollectKeys(*entry, path + "[]", out);
      }
    }
  }
}

TEST(FieldList, EveryScenarioKeyIsAListedField) {
  std::set<std::string> listed;
  for (const KeyRow& r : ScenarioKeys()) listed.insert(r.key);
  const fs::path root = fs::path(HIL_SOURCE_DIR) / "scenarios";
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (entry.path().extension() != ".toml") continue;
    // Sweep specs ([sweep], [[axis]]) are hil-sweep's format, not scenarios.
    if (entry.path().parent_path().filename() == "sweeps") continue;
    toml::parse_result parsed = toml::parse_file(entry.path().string());
    ASSERT_TRUE(parsed) << entry.path();
    std::vector<std::string> keys;
    CollectKeys(parsed.table(), "", &keys);
    for (const std::string& k : keys) {
      EXPECT_TRUE(listed.count(k)) << entry.path() << ": " << k << " is not a listed field";
    }
    ++files;
  }
  EXPECT_GE(files, 7);
}

TEST(FieldList, SweepSpecsAreNotScenarios) {
  // The folder the scenario check skips holds sweep specs (a base scenario
  // and [[axis]] tables), not scenarios.
  for (const auto& entry : fs::directory_iterator(fs::path(HIL_SOURCE_DIR) / "scenarios/sweeps")) {
    toml::parse_result parsed = toml::parse_file(entry.path().string());
    ASSERT_TRUE(parsed) << entry.path();
    EXPECT_TRUE(parsed.table().contains("base") && parsed.table().contains("axis")) << entry.path();
  }
}

// docs/scenario_keys.md is what the field lists generate (HIL_UPDATE_DOCS=1
// rewrites it).
TEST(FieldList, KeyReferenceIsGenerated) {
  const std::string generated = KeyReferenceDocument();
  const std::string path = std::string(HIL_SOURCE_DIR) + "/docs/scenario_keys.md";
  if (const char* update = std::getenv("HIL_UPDATE_DOCS"); update && std::string(update) == "1") {
    std::ofstream(path, std::ios::binary) << generated;
  }
  EXPECT_EQ(hil::testing::ReadText(path), generated)
      << "docs/scenario_keys.md differs from the field lists: run this test with HIL_UPDATE_DOCS=1";
}

// A run whose error is not finite did not do what it reports: hil-sim and
// hil-plant exit kRunFailed on the reason this gives.
TEST(RunError, NonFiniteErrorIsAReason) {
  plant::MetricsSummary m;
  m.periods = 10;
  m.rms_error_rad = 0.1;
  m.final_abs_error_rad = 0.2;
  EXPECT_EQ(plant::NonFiniteErrorReason(m), "");
  m.rms_error_rad = std::numeric_limits<double>::infinity();
  EXPECT_NE(plant::NonFiniteErrorReason(m).find("not finite"), std::string::npos);
  m.rms_error_rad = 0.1;
  m.final_abs_error_rad = std::nan("");
  EXPECT_NE(plant::NonFiniteErrorReason(m), "");
  EXPECT_EQ(plant::NonFiniteErrorReason(plant::MetricsSummary{}), "");  // no period: no figure
}

}  // namespace
}  // namespace hil::config
