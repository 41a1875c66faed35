dcslam_add_library(NAME dcslam_ground_texture
  SRCS mip_texture.cc ground_paint.cc ground_sprites.cc lawn_features.cc
       lawn_painter.cc marsh_painter.cc random_painter.cc ground_texture.cc
  DEPS dcslam_util Eigen3::Eigen ${OpenCV_LIBS})

dcslam_add_test(NAME ground_texture_mip_test SRCS mip_texture_test.cc
                DEPS dcslam_ground_texture)
dcslam_add_test(NAME ground_texture_test SRCS ground_texture_test.cc
                DEPS dcslam_ground_texture ${OpenCV_LIBS} TIMEOUT 300)
