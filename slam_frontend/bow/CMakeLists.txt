dcslam_add_library(NAME dcslam_bow
  SRCS bow_database.cc vocabulary.cc vocabulary_io.cc vocabulary_train.cc
  DEPS dcslam_util Eigen3::Eigen Threads::Threads)

dcslam_add_test(NAME bow_vocabulary_test SRCS vocabulary_test.cc
                DEPS dcslam_bow)
dcslam_add_test(NAME bow_vocabulary_io_test SRCS vocabulary_io_test.cc
                DEPS dcslam_bow)
dcslam_add_test(NAME bow_database_test SRCS bow_database_test.cc
                DEPS dcslam_bow)
dcslam_add_test(NAME bow_vocabulary_speed_test SRCS vocabulary_speed_test.cc
                DEPS dcslam_bow)
