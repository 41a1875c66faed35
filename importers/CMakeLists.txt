add_subdirectory(dataset)
