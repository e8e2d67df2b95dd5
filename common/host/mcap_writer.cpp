#include "common/host/mcap_writer.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cstring>

namespace hil::host {
namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";
constexpr std::size_t kMagicSize = 8;

enum Op : uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05,
  kChunk = 0x06, kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B,
  kMetadata = 0x0C, kMetadataIndex = 0x0D, kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};

// Little-endian field appenders (the spec's primitive types).
void U8(std::string& b, uint8_t v) { b.push_back(static_cast<char>(v)); }
template <typename T>
void Le(std::string& b, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void Str(std::string& b, const std::string& s) {
  Le<uint32_t>(b, static_cast<uint32_t>(s.size()));
  b += s;
}
void Map(std::string& b, const std::map<std::string, std::string>& m) {
  std::string entries;
  for (const auto& [k, v] : m) {
    Str(entries, k);
    Str(entries, v);
  }
  Str(b, entries);
}
std::string Record(uint8_t op, const std::string& content) {
  std::string r;
  U8(r, op);
  Le<uint64_t>(r, content.size());
  return r + content;
}

const std::array<uint32_t, 256>& CrcTable() {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1U) ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  return table;
}

// The chunk's records compressed as the spec names them ("zstd", "lz4": the
// LZ4 frame format); false when the library failed.
bool Compress(McapCompression c, const std::string& in, std::string& out) {
  if (c == McapCompression::kZstd) {
    out.resize(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 3);
    if (ZSTD_isError(n)) return false;
    out.resize(n);
    return true;
  }
  if (c == McapCompression::kLz4) {
    out.resize(LZ4F_compressFrameBound(in.size(), nullptr));
    const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr);
    if (LZ4F_isError(n)) return false;
    out.resize(n);
    return true;
  }
  out = in;
  return true;
}

}  // namespace

uint32_t Crc32(const void* data, std::size_t size, uint32_t crc) {
  const auto& t = CrcTable();
  const auto* p = static_cast<const uint8_t*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = t[(crc ^ p[i]) & 0xFFU] ^ (crc >> 8);
  return ~crc;
}

const char* ToString(McapCompression c) {
  switch (c) {
    case McapCompression::kZstd:
      return "zstd";
    case McapCompression::kLz4:
      return "lz4";
    case McapCompression::kNone:
      break;
  }
  return "";
}

McapWriter::~McapWriter() {
  if (file_ != nullptr) (void)Close();
}

Status McapWriter::Open(const std::string& path, const McapOptions& options) {
  path_ = path;
  options_ = options;
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) return Status::Fail(path, "cannot create the MCAP file");
  if (std::fwrite(kMagic, 1, kMagicSize, file_) != kMagicSize) {
    failed_ = true;
    return Status::Fail(path, "write failed");
  }
  position_ = kMagicSize;
  std::string header;
  Str(header, options.profile);
  Str(header, options.library);
  if (Status s = WriteRecord(kHeader, header); !s) return s;
  return std::fflush(file_) == 0 ? Status() : Status::Fail(path, "write failed");
}

Status McapWriter::WriteRecord(uint8_t op, const std::string& content) {
  if (file_ == nullptr || failed_) return Status::Fail(path_, "the MCAP file is not open");
  const std::string r = Record(op, content);
  if (std::fwrite(r.data(), 1, r.size(), file_) != r.size()) {
    failed_ = true;
    return Status::Fail(path_, "write failed");
  }
  position_ += r.size();
  return {};
}

uint16_t McapWriter::AddSchema(const std::string& name, const std::string& encoding,
                               const std::string& data) {
  const auto id = static_cast<uint16_t>(schemas_.size() + 1);
  schemas_.push_back({id, name, encoding, data});
  std::string c;
  Le<uint16_t>(c, id);
  Str(c, name);
  Str(c, encoding);
  Str(c, data);
  (void)WriteRecord(kSchema, c);
  return id;
}

uint16_t McapWriter::AddChannel(uint16_t schema_id, const std::string& topic,
                                const std::string& message_encoding,
                                const std::map<std::string, std::string>& metadata) {
  const auto id = static_cast<uint16_t>(channels_.size());
  channels_.push_back({id, schema_id, topic, message_encoding, metadata});
  std::string c;
  Le<uint16_t>(c, id);
  Le<uint16_t>(c, schema_id);
  Str(c, topic);
  Str(c, message_encoding);
  Map(c, metadata);
  (void)WriteRecord(kChannel, c);
  (void)std::fflush(file_);
  return id;
}

Status McapWriter::Write(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns,
                         const void* data, std::size_t size) {
  if (channel_id >= channels_.size()) return Status::Fail(path_, "message on an unknown channel");
  std::string c;
  Le<uint16_t>(c, channel_id);
  Le<uint32_t>(c, sequence_[channel_id]++);
  Le<uint64_t>(c, log_time_ns);
  Le<uint64_t>(c, publish_time_ns);
  c.append(static_cast<const char*>(data), size);
  if (chunk_.empty()) chunk_start_ns_ = chunk_end_ns_ = log_time_ns;
  chunk_start_ns_ = std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  chunk_ += Record(kMessage, c);
  if (message_count_ == 0) start_ns_ = end_ns_ = log_time_ns;
  start_ns_ = std::min(start_ns_, log_time_ns);
  end_ns_ = std::max(end_ns_, log_time_ns);
  ++message_count_;
  ++channel_counts_[channel_id];
  return chunk_.size() >= options_.chunk_bytes ? FlushChunk() : Status();
}

Status McapWriter::FlushChunk() {
  if (chunk_.empty()) return {};
  std::string compressed;
  if (!Compress(options_.compression, chunk_, compressed)) {
    failed_ = true;
    return Status::Fail(path_, std::string(ToString(options_.compression)) + " compression failed");
  }
  ChunkIndex ix{chunk_start_ns_, chunk_end_ns_, position_, 0, {}, 0, compressed.size(),
                chunk_.size()};
  std::string c;
  Le<uint64_t>(c, chunk_start_ns_);
  Le<uint64_t>(c, chunk_end_ns_);
  Le<uint64_t>(c, chunk_.size());
  Le<uint32_t>(c, Crc32(chunk_.data(), chunk_.size()));
  Str(c, ToString(options_.compression));
  Le<uint64_t>(c, compressed.size());
  c += compressed;
  if (Status s = WriteRecord(kChunk, c); !s) return s;
  ix.length = position_ - ix.offset;
  const uint64_t index_start = position_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::string m;
    Le<uint16_t>(m, channel);
    Le<uint32_t>(m, static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      Le<uint64_t>(m, t);
      Le<uint64_t>(m, off);
    }
    ix.index_offsets[channel] = position_;
    if (Status s = WriteRecord(kMessageIndex, m); !s) return s;
  }
  ix.index_length = position_ - index_start;
  chunks_.push_back(std::move(ix));
  chunk_.clear();
  chunk_index_.clear();
  return std::fflush(file_) == 0 ? Status() : Status::Fail(path_, "write failed");
}

Status McapWriter::Flush() { return FlushChunk(); }

Status McapWriter::AddMetadata(const std::string& name,
                               const std::map<std::string, std::string>& values) {
  std::string c;
  Str(c, name);
  Map(c, values);
  const uint64_t at = position_;
  if (Status s = WriteRecord(kMetadata, c); !s) return s;
  metadata_.push_back({at, position_ - at, name});
  return std::fflush(file_) == 0 ? Status() : Status::Fail(path_, "write failed");
}

// The Statistics record's content: counts, time range, messages per channel.
std::string McapWriter::StatisticsContent() const {
  std::string st;
  Le<uint64_t>(st, message_count_);
  Le<uint16_t>(st, static_cast<uint16_t>(schemas_.size()));
  Le<uint32_t>(st, static_cast<uint32_t>(channels_.size()));
  Le<uint32_t>(st, 0);  // attachments
  Le<uint32_t>(st, static_cast<uint32_t>(metadata_.size()));
  Le<uint32_t>(st, static_cast<uint32_t>(chunks_.size()));
  Le<uint64_t>(st, start_ns_);
  Le<uint64_t>(st, end_ns_);
  std::string counts;
  for (const auto& [ch, n] : channel_counts_) {
    Le<uint16_t>(counts, ch);
    Le<uint64_t>(counts, n);
  }
  Le<uint32_t>(st, static_cast<uint32_t>(counts.size()));
  st += counts;
  return st;
}

// The summary section's records from `summary_start` on; `offsets` gets the
// Summary Offset records (one per group).
std::string McapWriter::Summary(uint64_t summary_start, std::string* offsets) const {
  std::string out;
  const auto group = [&](uint8_t op, const std::vector<std::string>& contents) {
    if (contents.empty()) return;
    const uint64_t start = summary_start + out.size();
    for (const std::string& c : contents) out += Record(op, c);
    std::string so;
    U8(so, op);
    Le<uint64_t>(so, start);
    Le<uint64_t>(so, summary_start + out.size() - start);
    *offsets += Record(kSummaryOffset, so);
  };
  std::vector<std::string> recs;
  for (const Schema& s : schemas_) {
    std::string c;
    Le<uint16_t>(c, s.id);
    Str(c, s.name);
    Str(c, s.encoding);
    Str(c, s.data);
    recs.push_back(c);
  }
  group(kSchema, recs);
  recs.clear();
  for (const Channel& ch : channels_) {
    std::string c;
    Le<uint16_t>(c, ch.id);
    Le<uint16_t>(c, ch.schema_id);
    Str(c, ch.topic);
    Str(c, ch.encoding);
    Map(c, ch.metadata);
    recs.push_back(c);
  }
  group(kChannel, recs);
  group(kStatistics, {StatisticsContent()});
  recs.clear();
  for (const MetadataIndex& m : metadata_) {
    std::string c;
    Le<uint64_t>(c, m.offset);
    Le<uint64_t>(c, m.length);
    Str(c, m.name);
    recs.push_back(c);
  }
  group(kMetadataIndex, recs);
  recs.clear();
  for (const ChunkIndex& ix : chunks_) {
    std::string c;
    Le<uint64_t>(c, ix.start_ns);
    Le<uint64_t>(c, ix.end_ns);
    Le<uint64_t>(c, ix.offset);
    Le<uint64_t>(c, ix.length);
    std::string offs;
    for (const auto& [ch, off] : ix.index_offsets) {
      Le<uint16_t>(offs, ch);
      Le<uint64_t>(offs, off);
    }
    Le<uint32_t>(c, static_cast<uint32_t>(offs.size()));
    c += offs;
    Le<uint64_t>(c, ix.index_length);
    Str(c, ToString(options_.compression));
    Le<uint64_t>(c, ix.compressed_size);
    Le<uint64_t>(c, ix.uncompressed_size);
    recs.push_back(c);
  }
  group(kChunkIndex, recs);
  return out;
}

Status McapWriter::Close() {
  if (file_ == nullptr) return Status::Fail(path_, "the MCAP file is not open");
  Status s = FlushChunk();
  std::string end;
  Le<uint32_t>(end, 0);  // data section CRC: not computed
  if (s) s = WriteRecord(kDataEnd, end);
  if (s) {
    const uint64_t summary_start = position_;
    std::string offsets;
    std::string tail = Summary(summary_start, &offsets);
    const uint64_t offsets_start = summary_start + tail.size();
    tail += offsets;
    std::string footer;
    U8(footer, kFooter);
    Le<uint64_t>(footer, 20);
    Le<uint64_t>(footer, summary_start);
    Le<uint64_t>(footer, offsets_start);
    tail += footer;
    std::string crc;
    Le<uint32_t>(crc, Crc32(tail.data(), tail.size()));
    tail += crc;
    tail.append(kMagic, kMagicSize);
    if (std::fwrite(tail.data(), 1, tail.size(), file_) != tail.size()) {
      s = Status::Fail(path_, "write failed");
    }
  }
  if (std::fclose(file_) != 0 && s) s = Status::Fail(path_, "close failed");
  file_ = nullptr;
  return s;
}

}  // namespace hil::host
