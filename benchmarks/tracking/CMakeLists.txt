# Tracking evaluation and benchmarks: eval_tracking (the tracker with features beside the
# position-only baseline on the simulated scenes tracking_*.yaml, --json FILE, --svg DIR) and
# bench_tracking (per-frame update times with 15 tracks). docs/tracking.md, docs/benchmarks.md.
find_package(Threads REQUIRED)
safemanip_add_benchmark(eval_tracking SOURCES eval_tracking.cpp tracking_eval.cpp
  LIBS safemanip::tracking safemanip::sim Threads::Threads)
safemanip_add_benchmark(bench_tracking SOURCES bench_tracking.cpp tracking_eval.cpp
  LIBS safemanip::tracking safemanip::sim)
