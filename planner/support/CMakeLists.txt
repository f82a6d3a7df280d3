# SupportGen: the PLA cradle (a shell under a height-field top, contoured by the mold stage's OpenVDB adapter) and
# slicing it with PrusaSlicer's command line using data/profiles.
add_library(flexcast_support STATIC
    label_bitmap.cpp
    printable_fill.cpp
    support_generator.cpp
    prusa_slicer.cpp
    supportgen_command.cpp)
target_include_directories(flexcast_support PUBLIC ${PROJECT_SOURCE_DIR}/planner)
target_compile_definitions(flexcast_support PRIVATE FLEXCAST_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_link_libraries(flexcast_support PUBLIC flexcast_mold flexcast_planner)
set_property(GLOBAL APPEND PROPERTY FLEXMOLD_STAGE_LIBRARIES flexcast_support)
