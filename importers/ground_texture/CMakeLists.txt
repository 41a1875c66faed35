dcslam_add_library(NAME dcslam_ground_texture
  SRCS mip_texture.cc ground_paint.cc ground_sprites.cc lawn_painter.cc
       marsh_painter.cc random_painter.cc ground_texture.cc
  DEPS dcslam_util Eigen3::Eigen ${OpenCV_LIBS})
