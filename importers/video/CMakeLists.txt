dcslam_add_library(NAME dcslam_video_import
  SRCS camera_output.cc image_importer.cc video_importer.cc video_metadata.cc
       video_reader.cc
  DEPS dcslam_dataset dcslam_util opencv_videoio opencv_imgcodecs
       opencv_imgproc opencv_core)

dcslam_add_test(NAME video_metadata_test SRCS video_metadata_test.cc
                DEPS dcslam_video_import LABELS unit fuzz)
dcslam_add_test(NAME video_reader_test SRCS video_reader_test.cc
                DEPS dcslam_video_import ${OpenCV_LIBS})
dcslam_add_test(NAME video_importer_unit_test SRCS video_importer_test.cc
                DEPS dcslam_video_import ${OpenCV_LIBS})
dcslam_add_test(NAME image_importer_test SRCS image_importer_test.cc
                DEPS dcslam_video_import ${OpenCV_LIBS})
