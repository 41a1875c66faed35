add_subdirectory(dataset)
add_subdirectory(survey_path)
add_subdirectory(ground_texture)
add_subdirectory(simulator)
