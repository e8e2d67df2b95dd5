// The sweep's table (docs/sweep.md, "The table"): one CSV row per run, in run
// order — run, point, seed, controller, every axis by its name, completed,
// T, the design check's verdicts, then every metric of
// RunMetrics::Summary (or those the spec keeps). The pool that fills it on
// all cores, the shards of a Slurm array task, and their merge. Host-only.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hil_plant/sweep/sweep_spec.hpp"

namespace hil::plant::sweep {

/// The names of the RunMetrics::Summary columns, in table order.
[[nodiscard]] std::vector<std::string> MetricNames();

/// The table's header line (no newline).
[[nodiscard]] std::string Header(const Spec& spec);

/// Runs one planned run (engine only, no log) and formats its row (no
/// newline); `completed`: the loop answered every State.
[[nodiscard]] std::string RunRow(const Spec& spec, const RunPlan& plan,
                                 bool* completed = nullptr);

/// The rows of runs [first, last) in run order, computed by `workers` threads
/// each taking the next run index from a shared counter. `error`: the first
/// run whose scenario did not load (then rows are incomplete). `done(n)` is
/// called after each finished run (from the worker threads, serialized).
struct PoolResult {
  std::vector<std::string> rows;
  std::string error;
  uint64_t failed_runs = 0;  // runs whose loop did not complete (their row says completed = 0)
};
[[nodiscard]] PoolResult RunPool(const Expander& ex, uint64_t first, uint64_t last, int workers,
                                 const std::function<void(uint64_t)>& done = {});

/// The runs of array task `chunk` of `chunks`: [first, last).
struct Range {
  uint64_t first = 0, last = 0;
};
[[nodiscard]] Range ChunkRange(uint64_t runs, uint64_t chunk, uint64_t chunks);

/// The shard file of `chunk` in `dir`: DIR/shard-CHUNK.csv.
[[nodiscard]] std::string ShardPath(const std::string& dir, uint64_t chunk);

/// Writes `text` to `path` through PATH.part and a rename: a killed writer
/// leaves no file that looks complete.
[[nodiscard]] bool WriteAtomically(const std::string& path, const std::string& text,
                                   std::string* err);

/// Merges DIR/shard-0..K-1.csv into the table text. A shard that is missing,
/// has another header, or does not hold exactly its chunk's runs (rows whose
/// run index and axis values are what the spec expands to) is listed in
/// `bad` (chunk indices, ascending) with a reason in `why`.
struct MergeResult {
  std::string table;
  std::vector<uint64_t> bad;
  std::vector<std::string> why;
};
[[nodiscard]] MergeResult MergeShards(const Expander& ex, const std::string& dir, uint64_t chunks);

/// The axis cells of a run's row prefix "run,point,seed,controller,axes..."
/// (what the merge checks a shard row against).
[[nodiscard]] std::string RowKey(const Spec& spec, uint64_t run);

}  // namespace hil::plant::sweep
