# The ilslam library: every module of the system. Modules depend only on modules above them:
# core <- io <- eval <- dynamic <- sim (and later feature, aware, match, map, track, mapping, loop, optimize).
add_library(ilslam STATIC
  core/logging.cpp
  core/pose.cpp
  io/errors.cpp
  io/text_table.cpp
  io/association.cpp
  io/camera.cpp
  io/tum_dataset.cpp
  io/trajectory_io.cpp
  eval/alignment.cpp
  eval/statistics.cpp
  eval/ate.cpp
  eval/rpe.cpp
  eval/plot_svg.cpp
  dynamic/detection.cpp
  dynamic/yolo_v8.cpp
  sim/random.cpp
  sim/texture.cpp
  sim/scene.cpp
  sim/actors.cpp
  sim/camera_motion.cpp
  sim/renderer.cpp
  sim/sensor.cpp
  sim/cutouts.cpp
  sim/sequence.cpp
)
target_include_directories(ilslam PUBLIC ${CMAKE_SOURCE_DIR}/include PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(ilslam
  PUBLIC ilslam_flags Eigen3::Eigen ${OpenCV_LIBS} spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE yaml-cpp Ceres::ceres TBB::tbb)
target_compile_definitions(ilslam PUBLIC ILSLAM_VERSION="${PROJECT_VERSION}")
if(ILSLAM_HAVE_ONNXRUNTIME)
  target_link_libraries(ilslam PUBLIC onnxruntime::onnxruntime)
  target_compile_definitions(ilslam PUBLIC ILSLAM_HAVE_ONNXRUNTIME=1)
endif()
