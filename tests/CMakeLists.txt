find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(ilslam_tests
  test_association.cpp
  test_tum_dataset.cpp
  test_camera.cpp
  test_trajectory_io.cpp
  test_alignment.cpp
  test_eval_reference.cpp
  test_cli.cpp
  test_sim.cpp
  test_sim_hard.cpp
  test_sim_kidnap.cpp
  test_yolo.cpp
  test_slam.cpp
  test_dynamic.cpp
  test_lines.cpp
  test_report.cpp
  test_settings.cpp
  test_bad_input.cpp
  test_foundations.cpp
  test_generalisation.cpp
  test_vocabulary.cpp
  test_keyframe_database.cpp
  test_loop.cpp
  test_global_ba.cpp
  test_bonn.cpp
  test_bench.cpp
  test_method_presets.cpp
  test_map_file.cpp
  test_hard_tracking.cpp
  helpers/temp_dir.cpp
)
target_include_directories(ilslam_tests PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ilslam_tests PRIVATE ilslam ilslam_report ilslam_bench_suite GTest::gtest GTest::gtest_main yaml-cpp)  # yaml-cpp: test_settings reads the YAML written
target_compile_definitions(ilslam_tests PRIVATE
  ILSLAM_SHARED_DIR="${ILSLAM_SHARED_DIR}"
  ILSLAM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  ILSLAM_CLI="$<TARGET_FILE:ilslam_cli>")
add_dependencies(ilslam_tests ilslam_cli)
gtest_discover_tests(ilslam_tests DISCOVERY_TIMEOUT 60)

# The installed package as a user's project finds it (cmake --install, find_package(ilslam), build, run).
add_test(NAME Install.ConsumerBuildsAgainstTheInstalledPackage
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install_consumer
          -DWORK_DIR=${CMAKE_BINARY_DIR}/install_test -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run_test.cmake)
set_tests_properties(Install.ConsumerBuildsAgainstTheInstalledPackage PROPERTIES TIMEOUT 600)
