cmake_minimum_required(VERSION 3.22)
project(dcslam VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DCSLAM_BUILD_TESTS "Build the unit and integration tests" ON)
option(DCSLAM_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d)
find_package(SQLite3 REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
find_package(apriltag 3.3 REQUIRED)

# Resources (vocabulary, presets) are found from the build tree without install.
set(DCSLAM_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

include(cmake/DcslamHelpers.cmake)

if(DCSLAM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

add_subdirectory(colmap_ext)
add_subdirectory(importers)
add_subdirectory(exporters)
add_subdirectory(slam_frontend)
add_subdirectory(benchmarks)
if(DCSLAM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
