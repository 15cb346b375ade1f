# The SLAM library (libilslam, installed with its headers under include/ilslam/ and a CMake package): tracking,
# mapping, loop closing, dynamic removal, lines, settings, map files and dataset I/O. Modules depend only on modules
# below them in docs/DESIGN.md's order; nothing here includes eval/ or sim/.
# It is a shared library so that its users link only what its public headers need (Eigen, OpenCV core): Ceres,
# OpenCV DNN, ONNX Runtime, yaml-cpp, spdlog and TBB stay private to it.
add_library(ilslam_lib SHARED
  core/logging.cpp
  core/pose.cpp
  io/errors.cpp
  io/text_table.cpp
  io/association.cpp
  io/camera.cpp
  io/tum_dataset.cpp
  io/trajectory_io.cpp
  io/atomic_file.cpp
  io/sim_meta.cpp
  dynamic/detection.cpp
  dynamic/yolo_v8.cpp
  dynamic/onnxruntime_backend.cpp
  dynamic/detections_file.cpp
  dynamic/dynamic_filter.cpp
  dynamic/detection_memory.cpp
  feature/orb_extractor.cpp
  feature/line_extractor.cpp
  aware/feature_quality.cpp
  dynamic/line_filter.cpp
  map/map_line.cpp
  match/line_matcher.cpp
  map/frame.cpp
  map/map_point.cpp
  map/keyframe.cpp
  map/map.cpp
  map/map_file.cpp
  match/matcher.cpp
  loop/vocabulary.cpp
  loop/vocabulary_file.cpp
  loop/global_bundle_adjuster.cpp
  loop/keyframe_database.cpp
  loop/loop_closer.cpp
  match/bow_matcher.cpp
  optimize/reprojection_residual.cpp
  optimize/pose_optimizer.cpp
  optimize/bundle_adjustment.cpp
  mapping/local_mapper.cpp
  track/tracker.cpp
  frontend/frame_filter.cpp
  system.cpp
  settings/setting_kinds.cpp
  settings/settings_table.cpp
  settings/orbslam_settings.cpp
  settings/settings_io.cpp
  settings/method_presets.cpp
  map_snapshot.cpp
)
set_target_properties(ilslam_lib PROPERTIES OUTPUT_NAME ilslam EXPORT_NAME ilslam
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_include_directories(ilslam_lib
  PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(ilslam_lib
  PUBLIC Eigen3::Eigen opencv_core
  PRIVATE $<BUILD_INTERFACE:ilslam_flags> ${OpenCV_LIBS} Ceres::ceres spdlog::spdlog nlohmann_json::nlohmann_json
          yaml-cpp TBB::tbb Threads::Threads)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # Calls inside the library may be inlined as in a static build (no symbol interposition of our own functions).
  target_compile_options(ilslam_lib PRIVATE -fno-semantic-interposition)
endif()
if(ILSLAM_HAVE_ONNXRUNTIME)
  target_link_libraries(ilslam_lib PRIVATE onnxruntime::onnxruntime)
  target_compile_definitions(ilslam_lib PRIVATE ILSLAM_HAVE_ONNXRUNTIME=1)
  get_filename_component(ILSLAM_ONNXRUNTIME_LIB_DIR ${ONNXRUNTIME_LIBRARY} DIRECTORY)
  set_target_properties(ilslam_lib PROPERTIES INSTALL_RPATH "${ILSLAM_ONNXRUNTIME_LIB_DIR}")
endif()

# Evaluation (ATE, RPE, alignment, plots, kidnap recovery, the OpenCV odometry baseline) and the simulator: used by
# the command-line program, the tests and the benchmarks, not part of the SLAM library.
add_library(ilslam_eval STATIC
  eval/alignment.cpp
  eval/statistics.cpp
  eval/ate.cpp
  eval/rpe.cpp
  eval/bonn_groundtruth.cpp
  eval/plot_svg.cpp
  eval/kidnap_recovery.cpp
  eval/pose_lookup.cpp
  eval/place_match_error.cpp
)
if(ILSLAM_HAVE_OPENCV_RGBD)
  target_sources(ilslam_eval PRIVATE eval/odometry_baseline.cpp)
endif()
target_include_directories(ilslam_eval PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(ilslam_eval PUBLIC ilslam_lib ilslam_flags ${OpenCV_LIBS} spdlog::spdlog)

add_library(ilslam_sim STATIC
  sim/random.cpp
  sim/texture.cpp
  sim/scene.cpp
  sim/actors.cpp
  sim/camera_motion.cpp
  sim/renderer.cpp
  sim/sensor.cpp
  sim/cutouts.cpp
  sim/sequence.cpp
  sim/presets.cpp
  sim/kinect_effects.cpp
  sim/walk_styles.cpp
  sim/photo_people.cpp
  sim/photo_textures.cpp
  sim/scenes_extra.cpp
)
target_include_directories(ilslam_sim PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(ilslam_sim PUBLIC ilslam_lib ilslam_flags ${OpenCV_LIBS} spdlog::spdlog
  nlohmann_json::nlohmann_json PRIVATE TBB::tbb)

# Everything above with the internal headers (src/) and what they include: what the program, tests, benchmarks and
# fuzzers link.
add_library(ilslam INTERFACE)
target_include_directories(ilslam INTERFACE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(ilslam INTERFACE ilslam_lib ilslam_eval ilslam_sim ilslam_flags Eigen3::Eigen ${OpenCV_LIBS}
  Ceres::ceres spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(ilslam INTERFACE ILSLAM_VERSION="${PROJECT_VERSION}"
  $<$<BOOL:${ILSLAM_HAVE_ONNXRUNTIME}>:ILSLAM_HAVE_ONNXRUNTIME=1>
  $<$<BOOL:${ILSLAM_HAVE_OPENCV_RGBD}>:ILSLAM_HAVE_OPENCV_RGBD=1>)
