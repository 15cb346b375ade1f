cmake_minimum_required(VERSION 3.22)
project(ilslam VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(ILSLAM_NATIVE "Compile with -march=native (not portable)" OFF)
option(ILSLAM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ILSLAM_BUILD_BENCH "Build the Google Benchmark programs" ON)
set(ILSLAM_ONNXRUNTIME_DIR "${CMAKE_SOURCE_DIR}/.deps/onnxruntime" CACHE PATH
    "Folder with include/onnxruntime_cxx_api.h and lib/libonnxruntime.so (scripts/setup.sh fills it)")
set(ILSLAM_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH
    "The project's shared data (models, TUM reference data) used by tests and benchmarks")

# One set of flags for every target.
add_library(ilslam_flags INTERFACE)
target_compile_options(ilslam_flags INTERFACE -Wall -Wextra -Wno-unused-parameter)
if(ILSLAM_NATIVE)
  target_compile_options(ilslam_flags INTERFACE -march=native)
endif()
# libFuzzer targets under fuzz/ (docs/reliability.md). They need clang, and the library instrumented for coverage,
# so this option turns the whole build into an ASan + UBSan + coverage build (scripts/check.sh uses it for build-asan:
# one build for the sanitized tests and the fuzzers).
option(ILSLAM_BUILD_FUZZERS "Build the libFuzzer targets (clang; instruments the whole build with ASan and UBSan)" OFF)
if(ILSLAM_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ILSLAM_BUILD_FUZZERS needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  target_compile_options(ilslam_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  target_link_options(ilslam_flags INTERFACE -fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d video dnn)
# OpenCV contrib is optional: its rgbd module gives the `ilslam odometry` baseline (and its test), line_descriptor
# one benchmark (LBD line matching); the SLAM system needs neither.
option(ILSLAM_WITH_OPENCV_CONTRIB "Use OpenCV contrib's rgbd and line_descriptor modules when installed" ON)
set(ILSLAM_HAVE_OPENCV_RGBD OFF)
set(ILSLAM_HAVE_OPENCV_LINE_DESCRIPTOR OFF)
if(ILSLAM_WITH_OPENCV_CONTRIB AND TARGET opencv_rgbd)
  set(ILSLAM_HAVE_OPENCV_RGBD ON)
  list(APPEND OpenCV_LIBS opencv_rgbd)
endif()
if(ILSLAM_WITH_OPENCV_CONTRIB AND TARGET opencv_line_descriptor)
  set(ILSLAM_HAVE_OPENCV_LINE_DESCRIPTOR ON)
endif()
message(STATUS "OpenCV contrib: rgbd ${ILSLAM_HAVE_OPENCV_RGBD}, line_descriptor ${ILSLAM_HAVE_OPENCV_LINE_DESCRIPTOR}")
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)

# ONNX Runtime is optional: the OpenCV DNN detector backend is always built.
find_path(ONNXRUNTIME_INCLUDE_DIR onnxruntime_cxx_api.h PATHS ${ILSLAM_ONNXRUNTIME_DIR}/include NO_DEFAULT_PATH)
find_library(ONNXRUNTIME_LIBRARY onnxruntime PATHS ${ILSLAM_ONNXRUNTIME_DIR}/lib NO_DEFAULT_PATH)
if(ONNXRUNTIME_INCLUDE_DIR AND ONNXRUNTIME_LIBRARY)
  set(ILSLAM_HAVE_ONNXRUNTIME ON)
  add_library(onnxruntime::onnxruntime SHARED IMPORTED)
  set_target_properties(onnxruntime::onnxruntime PROPERTIES
    IMPORTED_LOCATION ${ONNXRUNTIME_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${ONNXRUNTIME_INCLUDE_DIR})
  message(STATUS "ONNX Runtime: ${ONNXRUNTIME_LIBRARY}")
else()
  set(ILSLAM_HAVE_ONNXRUNTIME OFF)
  message(STATUS "ONNX Runtime: not found (OpenCV DNN backend only)")
endif()

include(GNUInstallDirs)
add_subdirectory(src)
add_subdirectory(apps)
if(ILSLAM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ILSLAM_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(ILSLAM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# `cmake --install build --prefix P`: the SLAM library, its headers and the CMake package (find_package(ilslam),
# target ilslam::ilslam), the `ilslam` program and the shipped vocabulary (P/share/ilslam). docs/library.md.
include(CMakePackageConfigHelpers)
install(TARGETS ilslam_lib EXPORT ilslamTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ilslam DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT ilslamTargets NAMESPACE ilslam:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ilslam)
configure_package_config_file(cmake/ilslamConfig.cmake.in ${CMAKE_BINARY_DIR}/ilslamConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ilslam)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/ilslamConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/ilslamConfig.cmake ${CMAKE_BINARY_DIR}/ilslamConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ilslam)
install(TARGETS ilslam_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES vocab/ilslam_orb_vocab.bin DESTINATION ${CMAKE_INSTALL_DATADIR}/ilslam)
