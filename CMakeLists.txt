cmake_minimum_required(VERSION 3.18)
project(kinefit VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
include(GNUInstallDirs)

find_package(mujoco REQUIRED)
include(cmake/MujocoIncludeFix.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# Rendering: PNG frames with libpng; OSMesa's header (libosmesa6-dev) for the GL context, whose
# library is loaded at run time (src/render/gl_context.hpp), so no link to it.
find_package(PNG REQUIRED)
find_path(OSMESA_INCLUDE_DIR GL/osmesa.h REQUIRED)

# AddressSanitizer (leaks included) and UndefinedBehaviorSanitizer for tools/test_sanitized.sh;
# any report ends the process with an error. kinefit's own code (library, CLI, Python module)
# is instrumented; tests/ takes the options off again for the tests' own files (see there).
option(KINEFIT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (tools/test_sanitized.sh)" OFF)
set(KINEFIT_SANITIZE_OPTIONS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g1)
if(KINEFIT_SANITIZE)
  add_compile_options(${KINEFIT_SANITIZE_OPTIONS})
  add_link_options(-fsanitize=address,undefined)
endif()

# Where the installed executable looks for the shipped models when none are next to it.
set(KINEFIT_DATA_DIR "${CMAKE_INSTALL_FULL_DATADIR}/kinefit")

# The library: the public headers in include/kinefit/, everything else in src/ by layer.
# Position-independent so that the Python module (a shared object) can link it.
file(GLOB_RECURSE KINEFIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(kinefit_lib STATIC ${KINEFIT_SOURCES})
set_target_properties(kinefit_lib PROPERTIES OUTPUT_NAME kinefit EXPORT_NAME kinefit POSITION_INDEPENDENT_CODE ON)
target_include_directories(kinefit_lib
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(kinefit_lib PRIVATE
  KINEFIT_VERSION="${PROJECT_VERSION}"
  KINEFIT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  KINEFIT_DATA_DIR="${KINEFIT_DATA_DIR}")
target_compile_options(kinefit_lib PRIVATE -Wall -Wextra)
target_link_libraries(kinefit_lib PUBLIC mujoco::mujoco Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE NLopt::nlopt tinyxml2::tinyxml2 PNG::PNG ${CMAKE_DL_LIBS})
target_include_directories(kinefit_lib SYSTEM PRIVATE ${OSMESA_INCLUDE_DIR})
target_compile_features(kinefit_lib PUBLIC cxx_std_17)
add_library(kinefit::kinefit ALIAS kinefit_lib)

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

# cmake --install: the executable, the shipped models, and the library with its headers and
# a package config, so that another project's find_package(kinefit) gives kinefit::kinefit.
include(CMakePackageConfigHelpers)
set(KINEFIT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/kinefit)
install(TARGETS kinefit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY mjcf models DESTINATION ${CMAKE_INSTALL_DATADIR}/kinefit)
install(TARGETS kinefit_lib EXPORT kinefitTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/kinefit DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT kinefitTargets NAMESPACE kinefit:: DESTINATION ${KINEFIT_CMAKE_DIR})
configure_package_config_file(cmake/kinefitConfig.cmake.in ${CMAKE_BINARY_DIR}/kinefitConfig.cmake
  INSTALL_DESTINATION ${KINEFIT_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/kinefitConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/kinefitConfig.cmake ${CMAKE_BINARY_DIR}/kinefitConfigVersion.cmake
  cmake/MujocoIncludeFix.cmake DESTINATION ${KINEFIT_CMAKE_DIR})

option(KINEFIT_BUILD_TESTS "Build the test suite (GoogleTest, pytest, the install test)" ON)
if(KINEFIT_BUILD_TESTS)
  enable_testing()
endif()

# The Python module (import kinefit), built when Python's headers and pybind11 are there
# (tools/setup.sh installs python3-dev and pybind11-dev); into build/python/kinefit/.
option(KINEFIT_BUILD_PYTHON "Build the Python module when Python and pybind11 are found" ON)
if(KINEFIT_BUILD_PYTHON)
  # Debian's interpreter, whose numpy, pytest and pybind11 the packages provide, before any
  # other python3 on the PATH (a pyenv one, say).
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG QUIET)
  if(Python_FOUND AND pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "kinefit: no Python headers or pybind11; the Python module is not built")
  endif()
endif()

if(KINEFIT_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# libFuzzer targets of every reader; tools/fuzz.sh configures a clang build with this on.
option(KINEFIT_FUZZ "Build the libFuzzer targets (clang; tools/fuzz.sh)" OFF)
if(KINEFIT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
