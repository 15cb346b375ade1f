add_subdirectory(report)
# `ilslam bench`: suites, running their cells, tables (a library: the tests use it).
add_library(ilslam_bench_suite STATIC bench/suite.cpp bench/bench_runner.cpp bench/bench_tables.cpp)
target_include_directories(ilslam_bench_suite PUBLIC ${CMAKE_SOURCE_DIR}/apps ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(ilslam_bench_suite PUBLIC ilslam yaml-cpp)
add_executable(ilslam_cli
  main.cpp
  cmd_associate.cpp
  cmd_eval.cpp
  cmd_sim.cpp
  cmd_run.cpp
  cmd_odometry.cpp
  run_pipeline.cpp
  run_settings.cpp
  run_inputs.cpp
  run_frames.cpp
  run_metrics.cpp
  run_results.cpp
  frame_picture.cpp
  cmd_calibrate.cpp
  cmd_detect.cpp
  progress.cpp
  shared_paths.cpp
  cmd_report.cpp
  cmd_vocab.cpp
  cmd_bench.cpp
  interrupt.cpp
)
set_target_properties(ilslam_cli PROPERTIES OUTPUT_NAME ilslam)
target_include_directories(ilslam_cli PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(ilslam_cli PRIVATE ilslam ilslam_report ilslam_bench_suite CLI11::CLI11)
# Installed: the library beside the program's folder (P/bin, P/lib), ONNX Runtime where the build found it.
set(ILSLAM_CLI_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
if(ILSLAM_HAVE_ONNXRUNTIME)
  get_filename_component(ILSLAM_CLI_ORT_DIR ${ONNXRUNTIME_LIBRARY} DIRECTORY)
  list(APPEND ILSLAM_CLI_RPATH ${ILSLAM_CLI_ORT_DIR})
endif()
set_target_properties(ilslam_cli PROPERTIES INSTALL_RPATH "${ILSLAM_CLI_RPATH}")
