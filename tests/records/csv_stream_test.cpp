// The crash-safe record (common/host/csv_stream.hpp): Push allocates nothing
// and never blocks; a full queue counts the row as dropped; the file is
// PATH.part until Finish renames it; rows are complete and read back as the
// exact doubles; a full disk (a 64 KiB tmpfs, when the test may mount one)
// gives the file and errno and leaves no file under its final name and no
// half row; hil-sim on that disk exits 1 naming the file and the errno.
#include "common/host/csv_stream.hpp"

#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "common/host/alloc_counter.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using hil::testing::ReadText;

struct Row {
  uint64_t k;
  double v;
};
struct RowFormat {
  char* Append(const Row& r, char* out, char* end) const {
    out = hil::host::AppendUint(out, end, r.k);
    *out++ = ',';
    out = hil::host::AppendDouble(out, end, r.v);
    *out++ = '\n';
    return out;
  }
};
using Writer = hil::host::RowWriter<Row, RowFormat>;

class CsvStream : public hil::testing::TempDirTest {};

// Success, or the error's message as the failure.
::testing::AssertionResult Ok(const hil::host::Status& s) {
  if (s.ok()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << s.Message();
}

TEST_F(CsvStream, RowsStreamAsPartThenRenamedAndReadBackExactly) {
  const std::string path = dir_ + "/rows.csv";
  Writer w(1 << 14, RowFormat{});
  ASSERT_TRUE(Ok(w.Start(path, "k,v")));
  EXPECT_TRUE(fs::exists(path + ".part"));
  EXPECT_FALSE(fs::exists(path));
  const uint64_t allocs_before = hil::host::AllocationCount();
  const int n = 10000;
  for (int k = 0; k < n; ++k) ASSERT_TRUE(w.Push({static_cast<uint64_t>(k), std::sin(k) / 3.0}));
  EXPECT_EQ(hil::host::AllocationCount() - allocs_before, 0u) << "Push allocated";
  ASSERT_TRUE(Ok(w.Finish()));
  EXPECT_FALSE(fs::exists(path + ".part"));
  std::istringstream in(ReadText(path));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "k,v");
  int k = 0;
  while (std::getline(in, line)) {
    const auto comma = line.find(',');
    ASSERT_NE(comma, std::string::npos);
    EXPECT_EQ(std::stoull(line.substr(0, comma)), static_cast<uint64_t>(k));
    EXPECT_EQ(std::strtod(line.c_str() + comma + 1, nullptr), std::sin(k) / 3.0) << line;
    ++k;
  }
  EXPECT_EQ(k, n);
  EXPECT_EQ(w.rows(), static_cast<uint64_t>(n));
  EXPECT_EQ(w.dropped(), 0u);
}

TEST_F(CsvStream, RowsReachTheFileWithinTheFlushIntervalWhileRunning) {
  const std::string path = dir_ + "/live.csv";
  Writer w(1024, RowFormat{});
  ASSERT_TRUE(Ok(w.Start(path, "k,v")));
  for (uint64_t k = 0; k < 100; ++k) ASSERT_TRUE(w.Push({k, 1.5}));
  // The writer flushes at least every kFlushEveryNs; give it 10 intervals.
  std::string text;
  for (int i = 0; i < 100 && std::count(text.begin(), text.end(), '\n') < 101; ++i) {
    usleep(5000);
    text = ReadText(path + ".part");
  }
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 101) << "rows not on disk while running";
  ASSERT_TRUE(Ok(w.Finish()));
}

TEST_F(CsvStream, FullQueueCountsTheRowDroppedNeverBlocks) {
  Writer w(8, RowFormat{});
  // Not started: every push is dropped and counted (nothing blocks).
  for (uint64_t k = 0; k < 5; ++k) EXPECT_FALSE(w.Push({k, 0.0}));
  EXPECT_EQ(w.dropped(), 5u);
  ASSERT_TRUE(Ok(w.Start(dir_ + "/q.csv", "k,v")));
  // A burst far beyond the queue, faster than the 5 ms writer: some drop.
  uint64_t accepted = 0;
  for (uint64_t k = 0; k < 100000; ++k) accepted += w.Push({k, 0.0}) ? 1 : 0;
  ASSERT_TRUE(Ok(w.Finish()));
  EXPECT_GT(w.dropped(), 5u);
  EXPECT_EQ(w.rows(), accepted);
  EXPECT_EQ(accepted + w.dropped(), 100005u);
}

// hil-sim's producer: PushWaiting never drops. A ring of 64 rows and 200,000
// rows (several MiB, so the writer's periodic fdatasync runs many times):
// every row reaches the file, in order, exactly.
TEST_F(CsvStream, PushWaitingLosesNoRowThroughASmallRingAndPeriodicSyncs) {
  const std::string path = dir_ + "/wait.csv";
  Writer w(64, RowFormat{});
  w.SyncAsItGrows(true);
  ASSERT_TRUE(Ok(w.Start(path, "k,v")));
  const uint64_t n = 200000;
  for (uint64_t k = 0; k < n; ++k) ASSERT_TRUE(w.PushWaiting({k, std::cos(k) * 1e-3}));
  ASSERT_TRUE(Ok(w.Finish()));
  EXPECT_EQ(w.dropped(), 0u);
  EXPECT_EQ(w.rows(), n);
  const std::string text = ReadText(path);
  ASSERT_GT(text.size(), 2 * hil::host::CsvFile::kSyncEveryBytes);
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  uint64_t k = 0;
  while (std::getline(in, line)) {
    const auto comma = line.find(',');
    ASSERT_NE(comma, std::string::npos);
    ASSERT_EQ(std::stoull(line.substr(0, comma)), k);
    ASSERT_EQ(std::strtod(line.c_str() + comma + 1, nullptr), std::cos(k) * 1e-3) << line;
    ++k;
  }
  EXPECT_EQ(k, n);
}

TEST_F(CsvStream, ClearOutputsRemovesTheRunsFilesOnly) {
  for (const char* f : {"log.csv", "metrics.json.tmp", "log.csv.part", "candump.log"}) {
    std::ofstream(dir_ + "/" + f) << "old";
  }
  ASSERT_TRUE(Ok(hil::host::ClearOutputs(dir_, {"log.csv", "metrics.json"})));
  EXPECT_FALSE(fs::exists(dir_ + "/log.csv"));
  EXPECT_FALSE(fs::exists(dir_ + "/log.csv.part"));
  EXPECT_FALSE(fs::exists(dir_ + "/metrics.json.tmp"));
  EXPECT_TRUE(fs::exists(dir_ + "/candump.log"));  // not this program's file
}

// A 64 KiB tmpfs: needs root and mount(2) (skipped without them).
class FullDisk : public hil::testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    mnt_ = dir_ + "/small";
    fs::create_directory(mnt_);
    if (geteuid() != 0 || mount("tmpfs", mnt_.c_str(), "tmpfs", 0, "size=64k") != 0) {
      GTEST_SKIP() << "cannot mount a small tmpfs here (root and mount(2) needed)";
    }
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) umount(mnt_.c_str());
    TempDirTest::TearDown();
  }
  std::string mnt_;
  bool mounted_ = false;
};

TEST_F(FullDisk, WriteErrorNamesFileAndErrnoCutsToCompleteRowsNoFinalName) {
  const std::string path = mnt_ + "/rows.csv";
  Writer w(1 << 16, RowFormat{});
  ASSERT_TRUE(Ok(w.Start(path, "k,v")));
  for (uint64_t k = 0; k < 20000; ++k) {
    (void)w.Push({k, 0.1 * static_cast<double>(k)});
    if (k % 1000 == 0) usleep(1000);
  }
  const hil::host::Status finished = w.Finish();
  EXPECT_FALSE(finished.ok());
  const std::string err = finished.Message();
  EXPECT_NE(err.find(path + ".part"), std::string::npos) << err;
  EXPECT_NE(err.find("No space left on device"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(path)) << "a partial file under the final name";
  const std::string text = ReadText(path + ".part");
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "the file ends mid-row";
}

TEST_F(FullDisk, HilSimExitsOneNamingFileAndErrno) {
  std::string output;
  const std::string out = mnt_ + "/run";
  const int rc = hil::testing::RunCommand(std::string("'") + HIL_SIM_PATH + "' '" +
                                              HIL_SOURCE_DIR +
                                              "/scenarios/paper/example2_spsd.toml' --quiet "
                                              "--duration 5 --out '" + out + "'",
                                          &output);
  EXPECT_EQ(rc, 1) << output;
  EXPECT_NE(output.find(out + "/log.csv.part: No space left on device"), std::string::npos)
      << output;
  EXPECT_FALSE(fs::exists(out + "/log.csv"));
  EXPECT_FALSE(fs::exists(out + "/metrics.json"));
  const std::string text = ReadText(out + "/log.csv.part");
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "log.csv.part ends mid-row";
}

}  // namespace
