// hil-mcap-recover: an MCAP file cut short (its writer killed mid-run: no
// summary, no footer, perhaps half a chunk) rewritten whole: every schema,
// channel and metadata record, and every message of every complete chunk
// whose CRC-32 checks, in a new file with its summary and footer.
//
//   hil-mcap-recover IN.mcap [--out OUT.mcap]   (default IN.recovered.mcap)
//
// It reads records in order and stops at the first one that is cut or
// corrupt (named in the report). Exit codes: 0 written (a complete file too:
// it is copied through the same path); 1 the output could not be written;
// 2 bad arguments, or IN is not an MCAP file (no magic, no header).
#include <lz4frame.h>
#include <zstd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "common/host/mcap_writer.hpp"
#include "common/host/process_main.hpp"

namespace {

using hil::host::ExitCode;

struct Args {
  std::string in;
  std::string out;
};

void Define(CLI::App& app, Args& a) {
  app.add_option("in", a.in, "the MCAP file to recover")->required()->check(CLI::ExistingFile);
  app.add_option("--out", a.out, "the recovered file (default IN.recovered.mcap)");
}

constexpr const char* kExitCodes =
    "Exit codes: 0 written; 1 the output could not be written; 2 bad arguments, or the input\n"
    "is not an MCAP file.";

// A little-endian reader over a byte range; ok() false once it ran past the end.
class Cursor {
 public:
  Cursor(const char* p, std::size_t n) : p_(p), n_(n) {}
  template <typename T>
  T Le() {
    T v = 0;
    if (pos_ + sizeof(T) > n_) return fail(), v;
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      v |= static_cast<T>(static_cast<uint8_t>(p_[pos_ + i])) << (8 * i);
    }
    pos_ += sizeof(T);
    return v;
  }
  std::string Bytes(std::size_t len) {
    if (pos_ + len > n_) return fail(), std::string();
    std::string s(p_ + pos_, len);
    pos_ += len;
    return s;
  }
  std::string Str() { return Bytes(Le<uint32_t>()); }
  std::map<std::string, std::string> Map() {
    std::map<std::string, std::string> m;
    const std::string entries = Str();
    Cursor c(entries.data(), entries.size());
    while (c.ok() && !c.done()) {
      std::string k = c.Str();
      std::string v = c.Str();
      if (c.ok()) m[k] = v;
    }
    return m;
  }
  std::string Rest() { return Bytes(n_ - pos_); }
  [[nodiscard]] bool ok() const { return ok_; }
  [[nodiscard]] bool done() const { return pos_ >= n_; }
  [[nodiscard]] std::size_t pos() const { return pos_; }

 private:
  void fail() { ok_ = false; }
  const char* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

bool Decompress(const std::string& kind, const std::string& in, uint64_t size, std::string& out) {
  out.assign(size, '\0');
  if (kind.empty()) return (out = in).size() == size;
  if (kind == "zstd") {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
    return !ZSTD_isError(n) && n == size;
  }
  if (kind == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) return false;
    std::size_t dst = out.size(), src = in.size();
    const std::size_t r = LZ4F_decompress(ctx, out.data(), &dst, in.data(), &src, nullptr);
    LZ4F_freeDecompressionContext(ctx);
    return !LZ4F_isError(r) && dst == size;
  }
  return false;
}

struct Recovery {
  hil::host::McapWriter* w;
  std::map<uint16_t, uint16_t> schema_ids, channel_ids;  // old -> new
  uint64_t messages = 0, chunks = 0;
  std::string stop;  // why reading ended ("" : the footer was reached)
};

// One Message record's content, re-written on its new channel.
void Message(Recovery& r, const std::string& content) {
  Cursor c(content.data(), content.size());
  const auto channel = c.Le<uint16_t>();
  (void)c.Le<uint32_t>();
  const auto log_ns = c.Le<uint64_t>();
  const auto pub_ns = c.Le<uint64_t>();
  const std::string data = c.Rest();
  const auto it = r.channel_ids.find(channel);
  if (!c.ok() || it == r.channel_ids.end()) return;
  if (r.w->Write(it->second, log_ns, pub_ns, data.data(), data.size())) ++r.messages;
}

void Chunk(Recovery& r, const std::string& content, uint64_t at) {
  Cursor c(content.data(), content.size());
  (void)c.Le<uint64_t>();
  (void)c.Le<uint64_t>();
  const auto size = c.Le<uint64_t>();
  const auto crc = c.Le<uint32_t>();
  const std::string kind = c.Str();
  const std::string packed = c.Bytes(c.Le<uint64_t>());
  std::string records;
  if (!c.ok() || !Decompress(kind, packed, size, records) ||
      (crc != 0 && hil::host::Crc32(records.data(), records.size()) != crc)) {
    r.stop = "the chunk at byte " + std::to_string(at) + " does not decompress or fails its CRC";
    return;
  }
  Cursor in(records.data(), records.size());
  while (in.ok() && !in.done()) {
    const auto op = in.Le<uint8_t>();
    const std::string body = in.Bytes(in.Le<uint64_t>());
    if (in.ok() && op == 0x05) Message(r, body);
  }
  ++r.chunks;
}

// Copies one record; false at the footer or when reading must stop.
bool Record(Recovery& r, uint8_t op, const std::string& content, uint64_t at) {
  Cursor c(content.data(), content.size());
  switch (op) {
    case 0x03: {  // Schema
      const auto id = c.Le<uint16_t>();
      std::string name = c.Str(), encoding = c.Str(), data = c.Str();
      if (c.ok() && !r.schema_ids.count(id)) r.schema_ids[id] = r.w->AddSchema(name, encoding, data);
      break;
    }
    case 0x04: {  // Channel
      const auto id = c.Le<uint16_t>();
      const auto schema = c.Le<uint16_t>();
      std::string topic = c.Str(), encoding = c.Str();
      auto meta = c.Map();
      if (c.ok() && !r.channel_ids.count(id)) {
        r.channel_ids[id] = r.w->AddChannel(schema ? r.schema_ids[schema] : 0, topic, encoding, meta);
      }
      break;
    }
    case 0x05:
      Message(r, content);
      break;
    case 0x06:
      Chunk(r, content, at);
      return r.stop.empty();
    case 0x0C: {  // Metadata
      std::string name = c.Str();
      auto values = c.Map();
      if (c.ok()) (void)r.w->AddMetadata(name, values);
      break;
    }
    case 0x0F:  // Data End: the summary follows, rebuilt by the writer
      return false;
    default:
      break;
  }
  return true;
}

std::string Load(const Args& a, std::string* bytes) {
  std::ifstream in(a.in, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  *bytes = s.str();
  if (bytes->size() < 8 || bytes->compare(0, 8, std::string("\x89MCAP0\r\n", 8)) != 0) {
    return "not an MCAP file (no magic)";
  }
  return "";
}

hil::host::Result<std::string> LoadFile(const Args& a) {
  std::string bytes;
  if (const std::string why = Load(a, &bytes); !why.empty()) {
    return hil::host::Result<std::string>::Fail({a.in, "", why});
  }
  return hil::host::Result<std::string>::Ok(std::move(bytes));
}

ExitCode Run(const Args& a, const std::string& bytes) {
  const std::string out = a.out.empty() ? a.in + ".recovered.mcap" : a.out;
  hil::host::McapWriter w;
  hil::host::McapOptions o;
  Cursor c(bytes.data() + 8, bytes.size() - 8);
  std::string profile;
  if (c.Le<uint8_t>() == 0x01) {
    Cursor h(bytes.data() + 8 + 9, bytes.size() - 17);
    profile = h.Str();
  }
  o.profile = profile;
  if (auto s = w.Open(out, o); !s) {
    hil::host::PrintError("hil-mcap-recover", s.Message());
    return ExitCode::kIoError;
  }
  Recovery r{&w, {}, {}, 0, 0, ""};
  Cursor rec(bytes.data() + 8, bytes.size() - 8);
  bool complete = false;
  while (!rec.done()) {
    const uint64_t at = 8 + rec.pos();
    const auto op = rec.Le<uint8_t>();
    const auto len = rec.Le<uint64_t>();
    const std::string content = rec.Bytes(len);
    if (!rec.ok()) {
      r.stop = "the record at byte " + std::to_string(at) + " is cut";
      break;
    }
    if (!Record(r, op, content, at)) {
      complete = r.stop.empty();
      break;
    }
  }
  const hil::host::Status closed = w.Close();
  if (!closed) {
    hil::host::PrintError("hil-mcap-recover", closed.Message());
    return ExitCode::kIoError;
  }
  std::printf("hil-mcap-recover: wrote %s: %llu messages from %llu chunks; %s\n", out.c_str(),
              static_cast<unsigned long long>(r.messages), static_cast<unsigned long long>(r.chunks),
              complete ? "the input was complete" : ("reading stopped: " + r.stop).c_str());
  return ExitCode::kOk;
}

}  // namespace

int main(int argc, char** argv) {
  static const hil::host::Program<Args> kProgram{
      "hil-mcap-recover", "hil-mcap-recover: an MCAP file cut short, rewritten whole",
      kExitCodes, Define};
  return hil::host::ProcessMain(kProgram, argc, argv, LoadFile, Run);
}
