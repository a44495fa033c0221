#pragma once
// The main() of the stage benchmarks: KF_THREADS=n limits TBB to n threads (KF_THREADS=1: the
// CPU cost of each stage, which a loaded machine disturbs far less than the wall time of two
// threads).
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdlib>

namespace kf::bench {

inline int run_with_thread_limit(int argc, char** argv) {
  const char* threads = std::getenv("KF_THREADS");
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                  threads != nullptr ? std::max(1, std::atoi(threads))
                                                     : tbb::this_task_arena::max_concurrency());
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace kf::bench
