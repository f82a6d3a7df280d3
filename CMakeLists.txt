cmake_minimum_required(VERSION 3.25)
project(FlexCast VERSION 0.1 LANGUAGES C CXX)

# FlexCast: the FlexMold planner (planner/) and the casting workcell (cell/, drivers/,
# firmware_protocols/, sim/). Every dependency comes from a Debian 12 package
# (tools/debian-packages.txt); ./flexcast installs them.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# Warnings on for our own targets (third-party headers are SYSTEM includes).
add_compile_options(-Wall -Wextra -Wpedantic -Wno-deprecated-declarations)

list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenVDB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PNG REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
# lib3mf's pkg-config file also asks for -lzip, which only its static build needs.
find_library(LIB3MF_LIBRARY NAMES 3MF REQUIRED)
find_path(LIB3MF_INCLUDE_DIR Model/COM/NMR_DLLInterfaces.h PATH_SUFFIXES lib3mf REQUIRED)
add_library(lib3mf::lib3mf UNKNOWN IMPORTED)
set_target_properties(lib3mf::lib3mf PROPERTIES IMPORTED_LOCATION ${LIB3MF_LIBRARY}
                      INTERFACE_INCLUDE_DIRECTORIES ${LIB3MF_INCLUDE_DIR})


# flexcast_version.h: the version and commit each tool prints with --version.
find_package(Git QUIET)
set(FLEXCAST_GIT_COMMIT unknown)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --abbrev=12
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE FLEXCAST_GIT_COMMIT
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT FLEXCAST_GIT_COMMIT)
    set(FLEXCAST_GIT_COMMIT unknown)
  endif()
endif()
configure_file(tools/cmake/version.h.in ${PROJECT_BINARY_DIR}/generated/flexcast_version.h @ONLY)
include_directories(${PROJECT_BINARY_DIR}/generated)

enable_testing()
include(GoogleTest)

add_subdirectory(firmware_protocols)
add_subdirectory(planner)
add_subdirectory(drivers)
add_subdirectory(sim)
add_subdirectory(cell)
add_subdirectory(tests)
add_subdirectory(bench)
