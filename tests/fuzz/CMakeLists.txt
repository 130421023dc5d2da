# libFuzzer targets, one executable per reader (harnesses.hpp), configured only by tools/fuzz.sh
# (-DKINEFIT_FUZZ=ON with clang, tests and Python off). Only the layers the readers use are
# compiled, all with the fuzzer's coverage and AddressSanitizer + UndefinedBehaviorSanitizer.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "KINEFIT_FUZZ needs clang (libFuzzer): configure with CXX=clang++ (tools/fuzz.sh does)")
endif()
set(KINEFIT_FUZZ_FLAGS -g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=undefined)

file(GLOB KINEFIT_READER_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/src/util/*.cpp ${CMAKE_SOURCE_DIR}/src/model/*.cpp ${CMAKE_SOURCE_DIR}/src/io/*.cpp
     ${CMAKE_SOURCE_DIR}/src/options/option_text.cpp)
add_library(kinefit_fuzz_readers STATIC ${KINEFIT_READER_SOURCES} harnesses.cpp)
target_include_directories(kinefit_fuzz_readers PUBLIC ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/src
                           ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(kinefit_fuzz_readers PRIVATE KINEFIT_VERSION="${PROJECT_VERSION}"
  KINEFIT_SOURCE_DIR="${CMAKE_SOURCE_DIR}" KINEFIT_DATA_DIR="${KINEFIT_DATA_DIR}")
target_compile_options(kinefit_fuzz_readers PRIVATE ${KINEFIT_FUZZ_FLAGS})
target_link_libraries(kinefit_fuzz_readers PUBLIC mujoco::mujoco Eigen3::Eigen nlohmann_json::nlohmann_json
  Threads::Threads tinyxml2::tinyxml2)

set(KINEFIT_FUZZ_TARGETS keypoints_txt keypoints_npy keypoints_csv keypoints_trc layout_xml qpos_csv qpos_npy
    init_spec scale_spec frames_spec storage_mot coordinate_map)
add_custom_target(fuzz_all)
foreach(target ${KINEFIT_FUZZ_TARGETS})
  add_executable(fuzz_${target} fuzz_target.cpp)
  target_compile_definitions(fuzz_${target} PRIVATE KINEFIT_FUZZ_TARGET="${target}")
  target_compile_options(fuzz_${target} PRIVATE ${KINEFIT_FUZZ_FLAGS})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${target} PRIVATE kinefit_fuzz_readers)
  set_target_properties(fuzz_${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(fuzz_all fuzz_${target})
endforeach()
