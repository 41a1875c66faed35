dcslam_add_library(NAME dcslam_plot SRCS plot.cc plot_frame.cc
                   DEPS ${OpenCV_LIBS} Eigen3::Eigen dcslam_util)
dcslam_add_test(NAME plot_test SRCS plot_test.cc DEPS dcslam_plot)
