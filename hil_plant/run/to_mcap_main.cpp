// hil-to-mcap: a run directory's records as one MCAP file (docs/mcap.md).
//
//   hil-to-mcap RUN_DIR [--out FILE] [--compression zstd|lz4|none] [--chunk-kib N]
//
// Channels (JSON messages, each with a JSON schema):
//   /plant/log      every row of log.csv (the plant's truth: x, ẋ, τ, Δ, x_d, u, θ̂, ...)
//   /firmware/step  every row of firmware.csv (u and θ̂ per step), if present
//   /can/frames     every frame of candump.log (id, dlc, data bytes), if present
//   /can/NAME       every frame of a catalogue message (State, Command, FaultInject,
//                   RunControl, PlantStatus, FirmwareStatus) decoded by its field table
//                   (common/protocol/message_catalogue.hpp, the DBC's signals): node,
//                   e2e_crc_ok, each signal in physical units (null: not available)
// Metadata records: "scenario" (scenario.json), "metrics" (metrics.json's
// scalar keys), "run" (the directory and the files converted).
// Log times: /plant/log and /firmware/step on the run's clock (t_s, and
// step / control rate); /can/frames on the bus record's own clock, from its
// first frame (publish time: the capture's wall time). Exit codes: 0 written,
// 1 the file could not be written, 2 bad arguments or an unreadable run.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "common/host/mcap_writer.hpp"
#include "common/protocol/e2e.hpp"
#include "common/protocol/message_catalogue.hpp"
#include "common/host/output_files.hpp"
#include "common/host/process_main.hpp"

namespace {

using hil::host::ExitCode;
using hil::host::Json;

struct Args {
  std::string dir;
  std::string out;
  std::string compression = "zstd";
  int chunk_kib = 256;
};

void Define(CLI::App& app, Args& a) {
  app.add_option("run_dir", a.dir, "the run directory (hil-sim --out, run-hil --out, ...)")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("--out", a.out, "the MCAP file (default RUN_DIR/run.mcap)");
  app.add_option("--compression", a.compression, "chunk compression")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}));
  app.add_option("--chunk-kib", a.chunk_kib, "uncompressed KiB per chunk")
      ->check(CLI::Range(1, 65536));
}

constexpr const char* kExitCodes =
    "Exit codes: 0 written; 1 the MCAP file could not be written; 2 bad arguments or a run\n"
    "directory without a readable log.csv (the message names the file and line).";

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};

// A CSV of numbers with a header ("nan" allowed); file:line on error.
hil::host::Result<Table> ReadCsv(const std::string& path) {
  using R = hil::host::Result<Table>;
  std::ifstream in(path);
  if (!in) return R::Fail({path, "", "cannot read"});
  Table t;
  std::string line;
  if (!std::getline(in, line)) return R::Fail({path, "", "empty"});
  std::stringstream header(line);
  for (std::string c; std::getline(header, c, ',');) t.columns.push_back(c);
  for (int n = 2; std::getline(in, line); ++n) {
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) {
      char* end = nullptr;
      row.push_back(std::strtod(c.c_str(), &end));
      if (end == c.c_str() || *end != '\0') {
        return R::Fail({path + ":" + std::to_string(n), "", "'" + c + "': not a number"});
      }
    }
    if (row.size() != t.columns.size()) {
      return R::Fail({path + ":" + std::to_string(n), "", "a row of " + std::to_string(row.size()) +
                                                              " cells under a header of " +
                                                              std::to_string(t.columns.size())});
    }
    t.rows.push_back(std::move(row));
  }
  return R::Ok(std::move(t));
}

std::string SchemaOf(const std::vector<std::string>& columns) {
  Json props = Json::object();
  for (const std::string& c : columns) props[c] = {{"type", "number"}};
  return Json{{"type", "object"}, {"properties", props}}.dump();
}

// JSON numbers cannot be NaN: a NaN cell is null.
std::string RowJson(const Table& t, const std::vector<double>& row) {
  Json j = Json::object();
  for (std::size_t i = 0; i < t.columns.size(); ++i) {
    j[t.columns[i]] = std::isfinite(row[i]) ? Json(row[i]) : Json(nullptr);
  }
  return j.dump();
}

hil::host::Status WriteTable(hil::host::McapWriter& w, const std::string& topic, const Table& t,
                             const std::string& time_column, double time_scale_s) {
  const uint16_t schema = w.AddSchema(topic, "jsonschema", SchemaOf(t.columns));
  const uint16_t channel = w.AddChannel(schema, topic, "json");
  std::size_t time_index = 0;
  while (time_index < t.columns.size() && t.columns[time_index] != time_column) ++time_index;
  for (const auto& row : t.rows) {
    const double time_s = time_index < row.size() ? row[time_index] * time_scale_s : 0.0;
    const auto ns = static_cast<uint64_t>(std::llround(std::max(0.0, time_s) * 1e9));
    if (auto s = w.Write(channel, ns, RowJson(t, row)); !s) return s;
  }
  return {};
}

namespace protocol = hil::protocol;

// A field's raw value out of a payload word (Intel bit numbering).
int64_t RawOf(uint64_t word, const protocol::FieldInfo& f) {
  const uint64_t mask = f.length >= 64 ? ~uint64_t{0} : (uint64_t{1} << f.length) - 1U;
  uint64_t v = (word >> f.start) & mask;
  if (f.is_signed && ((v >> (f.length - 1U)) & 1U)) v |= ~mask;
  return static_cast<int64_t>(v);
}

// The JSON schema of a catalogue message's decoded channel.
std::string DecodedSchema(const protocol::MessageInfo& m) {
  Json props{{"node", {{"type", "integer"}}}, {"e2e_crc_ok", {{"type", "boolean"}}}};
  for (const protocol::FieldInfo& f : m.fields) {
    if (f.is_flags()) {
      for (uint8_t b = 0; b < f.bit_count; ++b) props[f.bit_names[b]] = {{"type", "boolean"}};
    } else {
      props[f.name] = {{"type", Json::array({"number", "null"})}};
    }
  }
  return Json{{"type", "object"}, {"title", m.name}, {"properties", props}}.dump();
}

// A frame of catalogue message `m`, decoded by its field table.
Json Decoded(const protocol::MessageInfo& m, const protocol::CanFrame& frame) {
  const uint64_t word = protocol::PayloadWord(frame);
  Json j{{"node", protocol::NodeIdOf(frame.id)},
         {"e2e_crc_ok", frame.dlc == m.dlc && protocol::E2eCrcMatches(m.data_id, frame)}};
  for (const protocol::FieldInfo& f : m.fields) {
    const int64_t raw = RawOf(word, f);
    if (f.is_flags()) {
      for (uint8_t b = 0; b < f.bit_count; ++b) j[f.bit_names[b]] = ((raw >> b) & 1) != 0;
    } else if (f.has_not_available && raw == f.raw_min - 1) {
      j[f.name] = nullptr;
    } else if (f.scale == 1.0) {
      j[f.name] = raw;  // an integer signal (counter, command, nonce)
    } else {
      j[f.name] = static_cast<double>(raw) / f.scale;
    }
  }
  return j;
}

struct FrameChannels {
  uint16_t raw = 0;
  std::map<const protocol::MessageInfo*, uint16_t> decoded;  // made on first use
};

hil::host::Status WriteFrame(hil::host::McapWriter& w, FrameChannels& ch,
                             const protocol::CanFrame& frame, const std::string& iface,
                             uint64_t log_ns, uint64_t wall_ns) {
  Json data = Json::array();
  for (uint8_t i = 0; i < frame.dlc; ++i) data.push_back(frame.data[i]);
  const std::string text =
      Json{{"interface", iface}, {"id", frame.id}, {"dlc", frame.dlc}, {"data", data}}.dump();
  if (auto s = w.Write(ch.raw, log_ns, wall_ns, text.data(), text.size()); !s) return s;
  const protocol::MessageInfo* m = protocol::FindMessage(frame.id);
  if (m == nullptr) return {};
  auto it = ch.decoded.find(m);
  if (it == ch.decoded.end()) {
    const uint16_t schema = w.AddSchema(m->name, "jsonschema", DecodedSchema(*m));
    it = ch.decoded.emplace(m, w.AddChannel(schema, std::string("/can/") + m->name, "json")).first;
  }
  const std::string decoded = Decoded(*m, frame).dump();
  return w.Write(it->second, log_ns, wall_ns, decoded.data(), decoded.size());
}

// candump -L lines: "(SECONDS.MICROS) IFACE ID#HEX".
hil::host::Status WriteFrames(hil::host::McapWriter& w, const std::string& path, int* frames) {
  std::ifstream in(path);
  if (!in) return {};
  const std::string schema =
      R"({"type":"object","properties":{"interface":{"type":"string"},"id":{"type":"integer"},)"
      R"("dlc":{"type":"integer"},"data":{"type":"array","items":{"type":"integer"}}}})";
  FrameChannels ch;
  ch.raw = w.AddChannel(w.AddSchema("can_frame", "jsonschema", schema), "/can/frames", "json");
  double first_s = -1;
  std::string line;
  while (std::getline(in, line)) {
    double t_s = 0;
    char iface[32] = {0}, text[64] = {0};
    if (std::sscanf(line.c_str(), "(%lf) %31s %63s", &t_s, iface, text) != 3) continue;
    const std::string f = text;
    const auto hash = f.find('#');
    if (hash == std::string::npos || (f.size() - hash - 1) % 2 != 0 ||
        (f.size() - hash - 1) / 2 > 8) {
      continue;
    }
    protocol::CanFrame frame{};
    frame.id = static_cast<uint32_t>(std::strtoul(f.substr(0, hash).c_str(), nullptr, 16));
    frame.dlc = static_cast<uint8_t>((f.size() - hash - 1) / 2);
    for (uint8_t i = 0; i < frame.dlc; ++i) {
      frame.data[i] = static_cast<uint8_t>(std::strtoul(f.substr(hash + 1 + 2 * i, 2).c_str(), nullptr, 16));
    }
    if (first_s < 0) first_s = t_s;
    const auto log_ns = static_cast<uint64_t>(std::llround((t_s - first_s) * 1e9));
    const auto wall_ns = static_cast<uint64_t>(std::llround(t_s * 1e9));
    if (auto s = WriteFrame(w, ch, frame, iface, log_ns, wall_ns); !s) return s;
    ++*frames;
  }
  return {};
}

std::map<std::string, std::string> Flat(const Json& j) {
  std::map<std::string, std::string> m;
  for (const auto& [k, v] : j.items()) m[k] = v.is_string() ? v.get<std::string>() : v.dump();
  return m;
}

Json ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Json::object();
  Json j = Json::parse(in, nullptr, false);
  return j.is_discarded() ? Json::object() : j;
}

hil::host::Result<Table> Load(const Args& a) { return ReadCsv(a.dir + "/log.csv"); }

ExitCode Run(const Args& a, const Table& log) {
  const std::string out = a.out.empty() ? a.dir + "/run.mcap" : a.out;
  hil::host::McapOptions o;
  o.compression = a.compression == "zstd"  ? hil::host::McapCompression::kZstd
                  : a.compression == "lz4" ? hil::host::McapCompression::kLz4
                                           : hil::host::McapCompression::kNone;
  o.chunk_bytes = static_cast<std::size_t>(a.chunk_kib) * 1024;
  o.profile = "";
  hil::host::McapWriter w;
  hil::host::Status s = w.Open(out, o);
  const Json scenario = ReadJson(a.dir + "/scenario.json");
  const Json metrics = ReadJson(a.dir + "/metrics.json");
  if (s) s = w.AddMetadata("scenario", {{"json", scenario.dump()}});
  if (s) s = WriteTable(w, "/plant/log", log, "t_s", 1.0);
  std::string files = "log.csv";
  if (auto fw = ReadCsv(a.dir + "/firmware.csv"); s && fw) {
    const double rate = metrics.value("control_rate_hz", 0.0);
    if (rate > 0) {
      s = WriteTable(w, "/firmware/step", *fw, "step", 1.0 / rate);
      files += ",firmware.csv";
    }
  }
  int frames = 0;
  if (s) s = WriteFrames(w, a.dir + "/candump.log", &frames);
  if (frames > 0) files += ",candump.log";
  Json scalars = Json::object();
  for (const auto& [k, v] : metrics.items()) {
    if (!v.is_object() && !v.is_array()) scalars[k] = v;
  }
  if (s) s = w.AddMetadata("metrics", Flat(scalars));
  if (s) s = w.AddMetadata("run", {{"directory", a.dir}, {"files", files}});
  const uint64_t messages = w.message_count();
  if (s) s = w.Close();
  if (!s) {
    hil::host::PrintError("hil-to-mcap", s.Message());
    return ExitCode::kIoError;
  }
  std::printf("hil-to-mcap: wrote %s: %llu messages (%zu log rows, %d frames), %s chunks\n",
              out.c_str(), static_cast<unsigned long long>(messages), log.rows.size(), frames,
              a.compression.c_str());
  return ExitCode::kOk;
}

}  // namespace

int main(int argc, char** argv) {
  static const hil::host::Program<Args> kProgram{
      "hil-to-mcap", "hil-to-mcap: a run directory's records as one MCAP file", kExitCodes,
      Define};
  return hil::host::ProcessMain(kProgram, argc, argv, Load, Run);
}
