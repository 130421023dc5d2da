cmake_minimum_required(VERSION 3.18)
project(kinefit VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
include(GNUInstallDirs)

find_package(mujoco REQUIRED)
# Debian's mujoco 2.2.2 config lists /usr/include/libqhull_r/, which only exists with
# libqhull-dev; CMake refuses non-existent interface include directories, so drop them.
get_target_property(_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_mj_inc_existing "")
foreach(_dir IN LISTS _mj_inc)
  if(EXISTS "${_dir}")
    list(APPEND _mj_inc_existing "${_dir}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mj_inc_existing}")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Where the installed executable looks for the shipped models when none are next to it.
set(KINEFIT_DATA_DIR "${CMAKE_INSTALL_FULL_DATADIR}/kinefit")

file(GLOB_RECURSE KINEFIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(kinefit_lib STATIC ${KINEFIT_SOURCES})
target_include_directories(kinefit_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(kinefit_lib PUBLIC
  KINEFIT_VERSION="${PROJECT_VERSION}"
  KINEFIT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  KINEFIT_DATA_DIR="${KINEFIT_DATA_DIR}")
target_compile_options(kinefit_lib PRIVATE -Wall -Wextra)
target_link_libraries(kinefit_lib PUBLIC mujoco::mujoco Eigen3::Eigen NLopt::nlopt
  tinyxml2::tinyxml2 nlohmann_json::nlohmann_json Threads::Threads)

# The CLI: its commands in a library of their own (tests call them), main.cpp parses the flags.
file(GLOB KINEFIT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
list(REMOVE_ITEM KINEFIT_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/app/main.cpp)
add_library(kinefit_cli STATIC ${KINEFIT_CLI_SOURCES})
target_include_directories(kinefit_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app)
target_compile_options(kinefit_cli PRIVATE -Wall -Wextra)
target_link_libraries(kinefit_cli PUBLIC kinefit_lib)

add_executable(kinefit app/main.cpp)
target_link_libraries(kinefit PRIVATE kinefit_cli CLI11::CLI11)
set_target_properties(kinefit PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

install(TARGETS kinefit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY mjcf models DESTINATION ${CMAKE_INSTALL_DATADIR}/kinefit)

option(KINEFIT_BUILD_TESTS "Build the GoogleTest suite" ON)
if(KINEFIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
