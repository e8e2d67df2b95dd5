// The MCAP writer's own invariants (the read-back by an independent reader
// is mcap_read_test.sh): CRC-32 as zlib's, the file's frame (magic at both
// ends, Header first, Footer last), a file that cannot be created.
#include "common/host/mcap_writer.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace {

TEST(McapWriter, Crc32IsTheIeeeCrcOfZlib) {
  EXPECT_EQ(hil::host::Crc32("123456789", 9), 0xCBF43926U);
  EXPECT_EQ(hil::host::Crc32("", 0), 0U);
  // Continuing a CRC over a second piece gives the CRC of the whole.
  EXPECT_EQ(hil::host::Crc32("6789", 4, hil::host::Crc32("12345", 5)), 0xCBF43926U);
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(McapWriter, FileStartsAndEndsWithTheMagicAndCountsWhatItWrote) {
  const std::string path = testing::TempDir() + "/w.mcap";
  hil::host::McapWriter w;
  hil::host::McapOptions o;
  o.chunk_bytes = 64;  // several chunks
  ASSERT_TRUE(w.Open(path, o));
  const uint16_t ch = w.AddChannel(w.AddSchema("s", "jsonschema", "{}"), "/t", "json");
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(w.Write(ch, i * 1000, "{\"i\":" + std::to_string(i) + "}"));
  EXPECT_FALSE(w.Write(7, 0, "{}"));  // an unknown channel is refused
  ASSERT_TRUE(w.Close());
  EXPECT_EQ(w.message_count(), 10u);
  EXPECT_GE(w.chunk_count(), 3u);
  const std::string f = ReadAll(path);
  const std::string magic("\x89MCAP0\r\n", 8);
  ASSERT_GT(f.size(), 16u);
  EXPECT_EQ(f.substr(0, 8), magic);
  EXPECT_EQ(f.substr(f.size() - 8), magic);
  EXPECT_EQ(static_cast<uint8_t>(f[8]), 0x01);                // Header first
  EXPECT_EQ(static_cast<uint8_t>(f[f.size() - 8 - 29]), 0x02);  // Footer: 1 + 8 + 20 bytes
}

TEST(McapWriter, AFileThatCannotBeCreatedIsAnError) {
  hil::host::McapWriter w;
  const hil::host::Status s = w.Open("/nonexistent-dir/x.mcap");
  ASSERT_FALSE(s);
  EXPECT_NE(s.Message().find("/nonexistent-dir/x.mcap"), std::string::npos);
}

}  // namespace
