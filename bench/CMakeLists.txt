add_executable(bench_eval bench_eval.cpp)
target_include_directories(bench_eval PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bench_eval PRIVATE ilslam benchmark::benchmark)

add_executable(bench_sim bench_sim.cpp)
target_include_directories(bench_sim PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bench_sim PRIVATE ilslam benchmark::benchmark)

add_executable(bench_detector bench_detector.cpp)
target_include_directories(bench_detector PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bench_detector PRIVATE ilslam benchmark::benchmark)
target_compile_definitions(bench_detector PRIVATE ILSLAM_SHARED_DIR="${ILSLAM_SHARED_DIR}")

if(ILSLAM_HAVE_OPENCV_LINE_DESCRIPTOR)
  add_executable(bench_line_matching bench_line_matching.cpp)
  target_include_directories(bench_line_matching PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(bench_line_matching PRIVATE ilslam opencv_line_descriptor)
endif()

add_executable(bench_relocalisation bench_relocalisation.cpp)
target_include_directories(bench_relocalisation PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bench_relocalisation PRIVATE ilslam)
