add_subdirectory(gcp)
add_subdirectory(exe)
