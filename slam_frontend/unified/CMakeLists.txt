# The unified documentation map: fragment alignment, linking and the
# dual-camera bundle adjustment, and the dual_mapper pipeline.
dcslam_add_library(NAME dcslam_unified
  SRCS unified_inputs.cc fragment_aligner.cc unified_output.cc unified_stages.cc
       dual_mapper.cc
  DEPS dcslam_linking dcslam_dual_optimization dcslam_documentation dcslam_localization dcslam_database
       dcslam_reconstruction dcslam_workspace dcslam_dataset dcslam_geometry
       dcslam_util)

dcslam_add_test(NAME unified_fragment_aligner_test
                SRCS fragment_aligner_test.cc DEPS dcslam_unified)
