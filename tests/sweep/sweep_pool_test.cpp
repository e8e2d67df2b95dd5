// The sweep's pool, shards and merge: the table does not depend on the
// worker count or the slicing; the merge refuses a missing, truncated or
// foreign shard and names its array index.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "hil_plant/sweep/sweep_spec.hpp"
#include "hil_plant/sweep/sweep_table.hpp"

namespace {

namespace sw = hil::plant::sweep;

const std::string kBases = "base = { spsd = \"" HIL_SOURCE_DIR
                           "/scenarios/paper/example2_spsd.toml\", z00 = \"" HIL_SOURCE_DIR
                           "/scenarios/paper/example2_z00.toml\" }\n";

std::shared_ptr<const sw::Expander> Make(const std::string& axes, double duration_s = 1.0) {
  auto s = sw::LoadSpecText(kBases + "duration_s = " + std::to_string(duration_s) + "\nseed = 3\n" + axes,
                            "pool-test.toml");
  EXPECT_TRUE(s) << s.error.Message();
  auto ex = sw::Expander::Make(*s.value);
  EXPECT_TRUE(ex) << ex.error.Message();
  return *ex.value;
}

const std::string kAxes =
    "[[axis]]\nname = \"delta_min\"\nvalues = [0.3, 0.7]\n"
    "[[axis]]\nname = \"beta_ratio\"\ndistribution = \"normal\"\nmean = 1\nsd = 0.2\n"
    "min = 0.5\nmax = 1.5\nsamples = 3\n";

std::string Table(const sw::Expander& ex, const sw::PoolResult& r) {
  std::string t = sw::Header(ex.spec()) + "\n";
  for (const auto& row : r.rows) t += row + "\n";
  return t;
}

std::string TempDir() {
  char tmpl[] = "/tmp/sweep-pool-test.XXXXXX";
  return mkdtemp(tmpl);
}

TEST(SweepPool, TheTableIsTheSameForOneAndTwoWorkers) {
  auto ex = Make(kAxes);
  const uint64_t n = ex->spec().runs();
  ASSERT_EQ(n, 12u);
  const sw::PoolResult one = sw::RunPool(*ex, 0, n, 1);
  const sw::PoolResult two = sw::RunPool(*ex, 0, n, 2);
  ASSERT_TRUE(one.error.empty()) << one.error;
  EXPECT_EQ(one.failed_runs, 0u);
  EXPECT_EQ(Table(*ex, one), Table(*ex, two));
  // Row i is run i; both controllers of a point differ in their metrics.
  for (uint64_t i = 0; i < n; ++i) {
    EXPECT_EQ(one.rows[i].rfind(std::to_string(i) + ",", 0), 0u) << one.rows[i];
  }
  EXPECT_NE(one.rows[0].substr(one.rows[0].find(",1,")), one.rows[1].substr(one.rows[1].find(",1,")));
  // Header: the axes by name, then every metric of the summary.
  const std::string h = sw::Header(ex->spec());
  EXPECT_EQ(h.rfind("run,point,seed,controller,delta_min,beta_ratio,completed,", 0), 0u) << h;
  for (const auto& m : sw::MetricNames()) EXPECT_NE(h.find("," + m), std::string::npos) << m;
}

TEST(SweepPool, ShardsMergeIntoTheInProcessTable) {
  auto ex = Make(kAxes);
  const uint64_t n = ex->spec().runs();
  const std::string full = Table(*ex, sw::RunPool(*ex, 0, n, 2));
  const std::string dir = TempDir();
  const uint64_t k = 5;  // uneven slices: 2, 2, 3, 2, 3 runs
  std::string err;
  for (uint64_t c = 0; c < k; ++c) {
    const sw::Range r = sw::ChunkRange(n, c, k);
    ASSERT_TRUE(sw::WriteAtomically(sw::ShardPath(dir, c), Table(*ex, sw::RunPool(*ex, r.first, r.last, 1)), &err)) << err;
  }
  sw::MergeResult m = sw::MergeShards(*ex, dir, k);
  EXPECT_TRUE(m.bad.empty());
  EXPECT_EQ(m.table, full);

  // Shard 1 missing, shard 3 truncated (its last row lost): both named.
  std::remove(sw::ShardPath(dir, 1).c_str());
  {
    std::ifstream in(sw::ShardPath(dir, 3));
    std::stringstream ss;
    ss << in.rdbuf();
    std::string t = ss.str();
    t = t.substr(0, t.rfind('\n', t.size() - 2) + 1);
    ASSERT_TRUE(sw::WriteAtomically(sw::ShardPath(dir, 3), t, &err));
  }
  m = sw::MergeShards(*ex, dir, k);
  EXPECT_EQ(m.bad, (std::vector<uint64_t>{1, 3}));
  ASSERT_EQ(m.why.size(), 2u);
  EXPECT_NE(m.why[0].find("missing"), std::string::npos) << m.why[0];
  EXPECT_NE(m.why[1].find("incomplete"), std::string::npos) << m.why[1];

  // A shard of another spec (other axis values) is refused too.
  auto other = Make("[[axis]]\nname = \"delta_min\"\nvalues = [0.3, 0.8]\n"
                    "[[axis]]\nname = \"beta_ratio\"\ndistribution = \"normal\"\nmean = 1\n"
                    "sd = 0.2\nmin = 0.5\nmax = 1.5\nsamples = 3\n");
  const sw::Range r4 = sw::ChunkRange(n, 4, k);
  ASSERT_TRUE(sw::WriteAtomically(sw::ShardPath(dir, 4), Table(*other, sw::RunPool(*other, r4.first, r4.last, 1)), &err));
  m = sw::MergeShards(*ex, dir, k);
  EXPECT_EQ(m.bad, (std::vector<uint64_t>{1, 3, 4}));
  for (uint64_t c = 0; c < k; ++c) std::remove(sw::ShardPath(dir, c).c_str());
  rmdir(dir.c_str());
}

TEST(SweepPool, NeutralAxisValuesReproduceTheBaseScenarioExactly) {
  // Δ minimum 0.5 (Example 2's own), ratios 1: the run is the base scenario's.
  auto ex = Make("[[axis]]\nname = \"delta_min\"\nvalues = [0.5]\n"
                 "[[axis]]\nname = \"inertia_ratio\"\nvalues = [1]\n"
                 "[[axis]]\nname = \"beta_ratio\"\nvalues = [1]\n"
                 "[[axis]]\nname = \"g_scale\"\nvalues = [1]\n",
                 45.0);  // through the schedule's dips (10-40 s)
  for (uint64_t i = 0; i < 2; ++i) {
    auto plan = ex->Plan(i);
    ASSERT_TRUE(plan) << plan.error.Message();
    auto base = hil::config::LoadScenario(ex->spec().base_files[i]);
    ASSERT_TRUE(base) << base.error.Message();
    sw::RunPlan direct = *plan.value;
    direct.scenario = *base.value;
    direct.scenario.controller.run.duration_s = 45.0;
    EXPECT_EQ(sw::RunRow(ex->spec(), *plan.value), sw::RunRow(ex->spec(), direct));
  }
}

TEST(SweepPool, ChunksCoverEveryRunOnce) {
  for (uint64_t n : {1u, 7u, 1000u}) {
    for (uint64_t k : {1u, 3u, 7u}) {
      if (k > n) continue;
      uint64_t next = 0;
      for (uint64_t c = 0; c < k; ++c) {
        const sw::Range r = sw::ChunkRange(n, c, k);
        EXPECT_EQ(r.first, next);
        EXPECT_GT(r.last, r.first);
        next = r.last;
      }
      EXPECT_EQ(next, n);
    }
  }
}

}  // namespace
