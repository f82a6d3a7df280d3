# SupportGen: the PLA cradle (a shell under a height-field top, carried by ribs, contoured by the mold stage's OpenVDB adapter) and
# slicing it with PrusaSlicer's command line using data/profiles.
add_library(flexcast_supportgen STATIC
    label_bitmap.cpp
    support_generator.cpp
    prusa_slicer.cpp
    supportgen_command.cpp)
target_include_directories(flexcast_supportgen PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(flexcast_supportgen PRIVATE FLEXCAST_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_link_libraries(flexcast_supportgen PUBLIC flexcast_moldgen flexcast_planner)
