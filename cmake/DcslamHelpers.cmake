# dcslam_add_library(NAME SRCS ... DEPS ...): one library per folder, like
# COLMAP_ADD_LIBRARY. Headers are included as "folder/sub/file.h" from the
# repository root.
function(dcslam_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS" ${ARGN})
  add_library(${ARG_NAME} STATIC ${ARG_SRCS})
  target_include_directories(${ARG_NAME} PUBLIC ${DCSLAM_SOURCE_DIR})
  target_link_libraries(${ARG_NAME} PUBLIC ${ARG_DEPS})
endfunction()

# dcslam_add_test(NAME SRCS ... DEPS ... [LABELS ...] [TIMEOUT s]
#                 [FIXTURES_REQUIRED ...]): one gtest executable per *_test.cc.
function(dcslam_add_test)
  if(NOT DCSLAM_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "NAME;TIMEOUT"
                        "SRCS;DEPS;LABELS;FIXTURES_REQUIRED;ENVIRONMENT"
                        ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SRCS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gtest
                                            GTest::gtest_main)
  add_test(NAME ${ARG_NAME} COMMAND ${ARG_NAME})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  set_tests_properties(${ARG_NAME} PROPERTIES TIMEOUT ${ARG_TIMEOUT}
                                              LABELS "${ARG_LABELS}")
  if(ARG_FIXTURES_REQUIRED)
    set_tests_properties(${ARG_NAME} PROPERTIES FIXTURES_REQUIRED
                                                "${ARG_FIXTURES_REQUIRED}")
  endif()
  set_property(TEST ${ARG_NAME} APPEND PROPERTY ENVIRONMENT
               "DCSLAM_SOURCE_DIR=${DCSLAM_SOURCE_DIR}"
               "DCSLAM_BINARY_DIR=${CMAKE_BINARY_DIR}" ${ARG_ENVIRONMENT})
endfunction()
