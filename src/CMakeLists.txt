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
  io/atomic_file.cpp
  io/sim_meta.cpp
  eval/alignment.cpp
  eval/statistics.cpp
  eval/ate.cpp
  eval/rpe.cpp
  eval/bonn_groundtruth.cpp
  eval/plot_svg.cpp
  eval/odometry_baseline.cpp
  eval/kidnap_recovery.cpp
  dynamic/detection.cpp
  dynamic/yolo_v8.cpp
  dynamic/onnxruntime_backend.cpp
  dynamic/detections_file.cpp
  dynamic/dynamic_filter.cpp
  dynamic/detection_memory.cpp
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
  loop/keyframe_database.cpp
  loop/loop_closer.cpp
  match/bow_matcher.cpp
  optimize/reprojection_residual.cpp
  optimize/pose_optimizer.cpp
  optimize/bundle_adjustment.cpp
  mapping/local_mapper.cpp
  track/tracker.cpp
  system.cpp
  settings/setting_kinds.cpp
  settings/settings_table.cpp
  settings/orbslam_settings.cpp
  settings/settings_io.cpp
  settings/method_presets.cpp
  map_snapshot.cpp
)
target_include_directories(ilslam PUBLIC ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(ilslam
  PUBLIC ilslam_flags Eigen3::Eigen ${OpenCV_LIBS} spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads
  PUBLIC Ceres::ceres
  PRIVATE yaml-cpp TBB::tbb)
target_compile_definitions(ilslam PUBLIC ILSLAM_VERSION="${PROJECT_VERSION}")
if(ILSLAM_HAVE_ONNXRUNTIME)
  target_link_libraries(ilslam PUBLIC onnxruntime::onnxruntime)
  target_compile_definitions(ilslam PUBLIC ILSLAM_HAVE_ONNXRUNTIME=1)
endif()
