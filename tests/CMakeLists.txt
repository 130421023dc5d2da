find_package(GTest REQUIRED)
include(GoogleTest)

# With KINEFIT_SANITIZE the tests' own files are not instrumented: the library they call is, and
# the runtime (linked into every test) still checks leaks process-wide. Instrumenting GoogleTest
# code triples its compile time (33 s vs 10 s of CPU a file), which CI cannot afford.
# Eigen allocates on its own 16-byte offset when AddressSanitizer is on (Memory.h checks
# __SANITIZE_ADDRESS__), so the tests must make the same choice, or a matrix the library made
# is freed at the wrong address ("attempting free on address which was not malloc()-ed").
if(KINEFIT_SANITIZE)
  get_directory_property(KINEFIT_TEST_COMPILE_OPTIONS COMPILE_OPTIONS)
  list(REMOVE_ITEM KINEFIT_TEST_COMPILE_OPTIONS ${KINEFIT_SANITIZE_OPTIONS})
  set_directory_properties(PROPERTIES COMPILE_OPTIONS "${KINEFIT_TEST_COMPILE_OPTIONS}")
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=0)
endif()

# One test executable per source module; each links the library and the shared fixture.
add_library(kinefit_test_support STATIC test_support.cpp)
# Tests reach the internal headers too (src/), and know where the sources are.
target_include_directories(kinefit_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(kinefit_test_support PUBLIC kinefit_cli GTest::gtest PNG::PNG)
target_compile_definitions(kinefit_test_support PUBLIC
  KINEFIT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  KINEFIT_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
  KINEFIT_CLI="$<TARGET_FILE:kinefit>")

function(kinefit_test path)
  string(REPLACE "/" "_" name ${path})  # api/test_model -> api_test_model
  add_executable(${name} ${path}.cpp)
  target_link_libraries(${name} PRIVATE kinefit_test_support)
  add_dependencies(${name} kinefit)  # end-to-end tests run the executable
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR} DISCOVERY_TIMEOUT 60)
endfunction()

# One line per test file (one file per source module), in folders by layer as src/ is.
kinefit_test(api/test_fit)
kinefit_test(api/test_fit_file)
kinefit_test(api/test_keypoints)
kinefit_test(api/test_model)
kinefit_test(api/test_outputs)
kinefit_test(api/test_reports)
kinefit_test(app/test_fit_batch)
kinefit_test(app/test_fit_command)
kinefit_test(app/test_fit_request)
kinefit_test(app/test_shards)
kinefit_test(app/test_summary_command)
kinefit_test(app/test_render_command)
kinefit_test(app/test_validate_command)
kinefit_test(eval/test_bench)
kinefit_test(eval/test_bench_agreement)
kinefit_test(eval/test_bench_robustness)
kinefit_test(eval/test_bench_speed)
kinefit_test(eval/test_compare_command)
kinefit_test(eval/test_corruption)
kinefit_test(eval/test_curve_agreement)
kinefit_test(eval/test_lowpass)
kinefit_test(eval/test_evaluation_commands)
kinefit_test(eval/test_metrics)
kinefit_test(eval/test_protocol)
kinefit_test(eval/test_score)
kinefit_test(eval/test_synthetic)
kinefit_test(io/test_initial_pose)
kinefit_test(io/test_keypoint_io)
kinefit_test(io/test_keypoint_write)
kinefit_test(io/test_motion_export)
kinefit_test(io/test_qpos_file)
kinefit_test(io/test_storage_file)
kinefit_test(io/test_coordinate_map)
kinefit_test(model/test_humanoid_model)
kinefit_test(model/test_inspect)
kinefit_test(model/test_kinepose_imvip22_model)
kinefit_test(model/test_layout)
kinefit_test(model/test_link_kinematics)
kinefit_test(model/test_mjcf_scaling)
kinefit_test(model/test_model)
kinefit_test(model/test_motion_axes)
kinefit_test(model/test_observable_joints)
kinefit_test(model/test_so3)
kinefit_test(model/test_virtual_keypoints)
kinefit_test(options/test_option_text)
kinefit_test(physics/test_contact_fit)
kinefit_test(physics/test_ground)
kinefit_test(physics/test_physics_checks)
kinefit_test(render/test_frame_draw)
kinefit_test(render/test_png_write)
kinefit_test(render/test_render_output)
kinefit_test(render/test_render_scene)
kinefit_test(render/test_video_pipe)
kinefit_test(report/test_report_page)
kinefit_test(report/test_svg_plot)
kinefit_test(solve/test_block_pentadiagonal)
kinefit_test(solve/test_block_tridiagonal)
kinefit_test(solve/test_fast_fit)
kinefit_test(solve/test_fit_variables)
kinefit_test(solve/test_frame_fit)
kinefit_test(solve/test_limb_restart)
kinefit_test(solve/test_link_loss)
kinefit_test(solve/test_link_residuals)
kinefit_test(solve/test_motion_statistics)
kinefit_test(solve/test_noisy_priors)
kinefit_test(solve/test_multi_start)
kinefit_test(solve/test_patch_fit)
kinefit_test(solve/test_jitter_cap)
kinefit_test(solve/test_root_placement)
kinefit_test(solve/test_segment_scales)
kinefit_test(solve/test_sequence_fit)
kinefit_test(solve/test_smoothing)
kinefit_test(solve/test_spike_filter)
kinefit_test(solve/test_temporal_term)
kinefit_test(util/test_atomic_file)
kinefit_test(util/test_child_process)
kinefit_test(util/test_interrupt)
kinefit_test(util/test_npy)
kinefit_test(util/test_parallel)
kinefit_test(util/test_paths)
kinefit_test(util/test_progress)

# The fuzz targets' harnesses, replayed over their corpora (tools/fuzz.sh runs them under libFuzzer).
add_library(kinefit_fuzz_harnesses STATIC fuzz/harnesses.cpp)
target_include_directories(kinefit_fuzz_harnesses PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(kinefit_fuzz_harnesses PUBLIC kinefit_lib)
kinefit_test(fuzz/test_corpus)
target_link_libraries(fuzz_test_corpus PRIVATE kinefit_fuzz_harnesses)

# An out-of-tree project built against `cmake --install` of this build (find_package(kinefit)).
add_test(NAME InstalledPackage.AConsumerBuildsAgainstItAndFitsLikeTheCli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${CMAKE_BINARY_DIR})

# The layers of src/ (README "Architecture"): no include reaches a higher layer.
add_test(NAME Architecture.NoIncludeReachesAHigherLayer COMMAND bash ${CMAKE_SOURCE_DIR}/tools/check_layers.sh)

# report.html in Debian's headless Chromium: screenshot not blank, plots and frames present, the
# video decoded, no console message (tools/test.sh installs chromium).
add_test(NAME BrowserReport.ChromiumShowsTheReportsPlotsFramesAndVideoWithoutConsoleMessages
         COMMAND bash ${CMAKE_SOURCE_DIR}/tools/browser_test.sh ${CMAKE_BINARY_DIR})
