add_subdirectory(report)
add_executable(ilslam_cli
  main.cpp
  cmd_associate.cpp
  cmd_eval.cpp
  cmd_sim.cpp
  cmd_run.cpp
  cmd_odometry.cpp
  run_pipeline.cpp
  frame_picture.cpp
  cmd_calibrate.cpp
  cmd_detect.cpp
  progress.cpp
  shared_paths.cpp
  cmd_report.cpp
  cmd_vocab.cpp
  interrupt.cpp
)
set_target_properties(ilslam_cli PROPERTIES OUTPUT_NAME ilslam)
target_include_directories(ilslam_cli PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(ilslam_cli PRIVATE ilslam ilslam_report CLI11::CLI11)
