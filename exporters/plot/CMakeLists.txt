dcslam_add_library(NAME dcslam_plot SRCS plot.cc plot_frame.cc plot_spec.cc
                   DEPS ${OpenCV_LIBS} Eigen3::Eigen dcslam_util)
dcslam_add_test(NAME plot_test SRCS plot_test.cc DEPS dcslam_plot)
dcslam_add_test(NAME plot_spec_test SRCS plot_spec_test.cc DEPS dcslam_plot)
