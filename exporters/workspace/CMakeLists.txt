dcslam_add_library(NAME dcslam_workspace SRCS workspace.cc DEPS dcslam_util)
dcslam_add_test(NAME workspace_test SRCS workspace_test.cc
                DEPS dcslam_workspace)
