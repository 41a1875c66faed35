add_subdirectory(exe)
