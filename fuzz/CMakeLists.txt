# libFuzzer targets, one per parser (ILSLAM_BUILD_FUZZERS=ON, clang). The whole build is then instrumented for
# coverage with ASan and UBSan (see the top-level CMakeLists), so the targets see into the library's parsers.
# Run: build-asan/bin/fuzz_NAME CORPUS_DIR fuzz/seeds/NAME  (bench/fuzz.sh runs them all; scripts/check.sh briefly).
set(ILSLAM_FUZZ_TARGETS tum_list associations trajectory detections settings meta_json map_file)
foreach(name ${ILSLAM_FUZZ_TARGETS})
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ilslam)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
add_custom_target(ilslam_fuzzers)
foreach(name ${ILSLAM_FUZZ_TARGETS})
  add_dependencies(ilslam_fuzzers fuzz_${name})
endforeach()
