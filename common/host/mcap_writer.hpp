// An MCAP writer (the MCAP file format, mcap.dev/spec, version 0: magic,
// records of opcode + uint64 length + content, little-endian), written by
// this project from the specification.
//
// Layout: magic, Header; Schema and Channel records as they are added (outside
// chunks, so a cut file still names every channel); Message records gathered
// into Chunks (zstd, lz4 frame or none; CRC-32 of the uncompressed records),
// each Chunk followed by its Message Index records; Metadata records; at
// Close() Data End, the summary (Schemas, Channels, Statistics, Metadata
// Indexes, Chunk Indexes, Summary Offsets), Footer (with the summary's
// CRC-32) and the closing magic.
//
// Crash safety: a chunk and its indexes are written and flushed to the
// kernel whole, so a process killed at any point leaves a file whose every
// complete chunk a streaming reader gets (mcap-recover rebuilds the summary
// from them). HOST-ONLY.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "common/error/error.hpp"

namespace hil::host {

enum class McapCompression : uint8_t { kNone, kZstd, kLz4 };

[[nodiscard]] const char* ToString(McapCompression c);  // "", "zstd", "lz4" (the spec's names)

struct McapOptions {
  McapCompression compression = McapCompression::kZstd;
  std::size_t chunk_bytes = 256 * 1024;  // uncompressed records per chunk, at most about
  std::string profile;                   // the Header's profile ("" : none)
  std::string library = "hil_bench";
};

class McapWriter {
 public:
  McapWriter() = default;
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Creates `path` (truncating) and writes the magic and the Header.
  [[nodiscard]] Status Open(const std::string& path, const McapOptions& options = {});
  /// A schema (ids from 1); `encoding` e.g. "jsonschema", `data` its text.
  [[nodiscard]] uint16_t AddSchema(const std::string& name, const std::string& encoding,
                                   const std::string& data);
  /// A channel (ids from 0) on `schema_id` (0: no schema).
  [[nodiscard]] uint16_t AddChannel(uint16_t schema_id, const std::string& topic,
                                    const std::string& message_encoding,
                                    const std::map<std::string, std::string>& metadata = {});
  /// One message; times in ns on the run's clock (docs/mcap.md).
  [[nodiscard]] Status Write(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns,
                             const void* data, std::size_t size);
  [[nodiscard]] Status Write(uint16_t channel_id, uint64_t log_time_ns, const std::string& data) {
    return Write(channel_id, log_time_ns, log_time_ns, data.data(), data.size());
  }
  /// A Metadata record (written at once, outside chunks).
  [[nodiscard]] Status AddMetadata(const std::string& name,
                                   const std::map<std::string, std::string>& values);
  /// Flushes the open chunk (a cut file keeps everything before this call).
  [[nodiscard]] Status Flush();
  /// The last chunk, Data End, summary, Footer, magic; closes the file.
  [[nodiscard]] Status Close();

  [[nodiscard]] uint64_t message_count() const { return message_count_; }
  [[nodiscard]] uint32_t chunk_count() const { return static_cast<uint32_t>(chunks_.size()); }

 private:
  struct Schema {
    uint16_t id;
    std::string name, encoding, data;
  };
  struct Channel {
    uint16_t id, schema_id;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
  };
  struct ChunkIndex {
    uint64_t start_ns, end_ns, offset, length;
    std::map<uint16_t, uint64_t> index_offsets;
    uint64_t index_length, compressed_size, uncompressed_size;
  };
  struct MetadataIndex {
    uint64_t offset, length;
    std::string name;
  };

  Status WriteRecord(uint8_t op, const std::string& content);
  Status FlushChunk();
  std::string Summary(uint64_t summary_start, std::string* offsets) const;
  std::string StatisticsContent() const;

  std::FILE* file_ = nullptr;
  std::string path_;
  McapOptions options_;
  uint64_t position_ = 0;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<ChunkIndex> chunks_;
  std::vector<MetadataIndex> metadata_;
  // The open chunk: its records, and per channel (log time, offset) pairs.
  std::string chunk_;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
  uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::map<uint16_t, uint32_t> sequence_;
  std::map<uint16_t, uint64_t> channel_counts_;
  uint64_t message_count_ = 0, start_ns_ = 0, end_ns_ = 0;
  bool failed_ = false;
};

/// CRC-32 (IEEE 802.3, as zlib's crc32) of `size` bytes, continuing `crc`.
[[nodiscard]] uint32_t Crc32(const void* data, std::size_t size, uint32_t crc = 0);

}  // namespace hil::host
