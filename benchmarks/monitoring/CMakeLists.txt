# Monitoring benchmarks: the workspace monitor's fused update of the simulated use case beside
# OctoMap's insertPointCloud, its distance query beside FCL's octree distance, and its
# end-to-end latency in a real-time replay. The simulator glue is shared with the tests.
safemanip_add_benchmark(bench_monitoring SOURCES bench_monitoring.cpp
  LIBS safemanip::monitoring safemanip::sim fcl octomap)
target_include_directories(bench_monitoring PRIVATE "${PROJECT_SOURCE_DIR}/tests")

# eval_monitoring: conservativeness and the price of safety over randomized simulated scenes
# (a program, not a Google Benchmark; the scene generator and checks are the test's).
add_executable(eval_monitoring eval_monitoring.cpp)
target_link_libraries(eval_monitoring PRIVATE safemanip::monitoring safemanip::sim)
target_include_directories(eval_monitoring PRIVATE "${PROJECT_SOURCE_DIR}/tests")
safemanip_set_warnings(eval_monitoring)
