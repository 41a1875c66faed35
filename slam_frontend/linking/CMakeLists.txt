# Fragment linker: guided cross-fragment landmark matching and merging, and
# the database rows of the linked image pairs.
dcslam_add_library(NAME dcslam_linking
  SRCS point_grid.cc link_matching.cc link_merge.cc fragment_linker.cc
       link_pairs.cc
  DEPS dcslam_solvers dcslam_features dcslam_reconstruction dcslam_database
       dcslam_geometry dcslam_util Eigen3::Eigen ${OpenCV_LIBS})

dcslam_add_test(NAME linking_point_grid_test SRCS point_grid_test.cc
                DEPS dcslam_linking)
dcslam_add_test(NAME linking_fragment_linker_test
                SRCS fragment_linker_test.cc DEPS dcslam_linking)
dcslam_add_test(NAME linking_link_pairs_test SRCS link_pairs_test.cc
                DEPS dcslam_linking)
