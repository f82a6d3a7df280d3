# tests/cell: mirrors cell/.
add_subdirectory(api)
