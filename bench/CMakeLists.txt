add_executable(bench_eval bench_eval.cpp)
target_include_directories(bench_eval PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bench_eval PRIVATE ilslam benchmark::benchmark)

add_executable(bench_sim bench_sim.cpp)
target_include_directories(bench_sim PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bench_sim PRIVATE ilslam benchmark::benchmark)
