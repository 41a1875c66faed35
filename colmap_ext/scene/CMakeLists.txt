include(database.cmake OPTIONAL)
include(reconstruction.cmake OPTIONAL)
