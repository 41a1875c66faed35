add_subdirectory(trajectory_eval)
if(DCSLAM_BUILD_BENCHMARKS)
  add_subdirectory(micro)
endif()
