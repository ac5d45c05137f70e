# eval_monitoring: conservativeness and the price of safety over randomized simulated scenes
# (a program, not a Google Benchmark; the scene generator and checks are the test's).
add_executable(eval_monitoring eval_monitoring.cpp)
target_link_libraries(eval_monitoring PRIVATE safemanip::monitoring safemanip::sim)
target_include_directories(eval_monitoring PRIVATE "${PROJECT_SOURCE_DIR}/tests")
safemanip_set_warnings(eval_monitoring)
