# Google Benchmark micro-benchmarks of the hot paths. Not CTest tests: only
# a quick smoke run keeps them building and running.
find_package(benchmark REQUIRED)

# Rendered benchmark inputs (survey simulator, "small" preset).
dcslam_add_library(NAME dcslam_micro_inputs
  SRCS micro_inputs.cc
  DEPS dcslam_simulator dcslam_util ${OpenCV_LIBS})

# One translation unit per area keeps the Ceres-heavy one apart.
add_executable(dcslam_micro_benchmarks
  micro_benchmarks_main.cc features_benchmark.cc tracking_benchmark.cc
  optimization_benchmark.cc)
target_link_libraries(dcslam_micro_benchmarks PRIVATE
  dcslam_micro_inputs dcslam_localization dcslam_documentation
  dcslam_features dcslam_optimization benchmark::benchmark)

if(DCSLAM_BUILD_TESTS)
  # min_time is plain seconds in Google Benchmark 1.7. Skipped benchmarks
  # (SkipWithError: unrealistic inputs, exceptions) fail the smoke test.
  add_test(NAME micro_benchmarks_smoke
           COMMAND dcslam_micro_benchmarks --benchmark_min_time=0.01
                   --benchmark_filter=.)
  set_tests_properties(micro_benchmarks_smoke PROPERTIES
    LABELS unit TIMEOUT 120 FAIL_REGULAR_EXPRESSION "ERROR OCCURRED")
endif()
