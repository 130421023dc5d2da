find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per source module; each links the library and the shared fixture.
add_library(kinefit_test_support STATIC test_support.cpp)
target_link_libraries(kinefit_test_support PUBLIC kinefit_lib GTest::gtest)
target_compile_definitions(kinefit_test_support PUBLIC
  KINEFIT_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
  KINEFIT_CLI="$<TARGET_FILE:kinefit>")

function(kinefit_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE kinefit_test_support)
  add_dependencies(${name} kinefit)  # end-to-end tests run the executable
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR} DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB KINEFIT_TEST_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(_file IN LISTS KINEFIT_TEST_FILES)
  get_filename_component(_name ${_file} NAME_WE)
  if(NOT _name STREQUAL "test_support")
    kinefit_test(${_name})
  endif()
endforeach()
