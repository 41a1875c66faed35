dcslam_add_library(NAME dcslam_database
  SRCS database.cc database_dcslam.cc database_features.cc database_sql.cc
  DEPS dcslam_util dcslam_sensor SQLite::SQLite3 Eigen3::Eigen)
dcslam_add_test(NAME scene_database_test
                SRCS database_test.cc database_interop_test.cc
                DEPS dcslam_database)
