#!/bin/bash
# The file-parser fuzzers (not fuzz_settings, which needs the whole library) built from the few sources they
# use, into build-fuzz/bin: minutes instead of the full instrumented build of ILSLAM_BUILD_FUZZERS. Usage:
#   fuzz/build_quick.sh && build-fuzz/bin/fuzz_detections CORPUS fuzz/seeds/detections -max_total_time=20
set -e
cd "$(dirname "$0")/.."
mkdir -p build-fuzz/obj build-fuzz/bin
F="-std=c++20 -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -DFMT_SHARED -DSPDLOG_COMPILED_LIB -DSPDLOG_FMT_EXTERNAL -DSPDLOG_SHARED_LIB -Iinclude -Isrc -Itests -Ifuzz -isystem /usr/include/eigen3 -isystem /usr/include/opencv4"
SRCS="io/errors io/text_table io/association io/camera io/tum_dataset io/trajectory_io io/atomic_file io/sim_meta dynamic/detections_file dynamic/detection eval/ate eval/alignment eval/statistics core/pose"
rm -f build-fuzz/obj/*.o  # headers change under the sources: always rebuild (a few files)
JOBS=${ILSLAM_JOBS:-$(nproc)}
compile() {  # compile OBJ_DIR SOURCE...: the library sources into OBJ_DIR, JOBS at a time
  local dir=$1; shift
  printf '%s\n' "$@" | xargs -P "$JOBS" -I{} sh -c "clang++-14 $F -c src/{}.cpp -o $dir/\$(echo {} | tr / _).o"
}
compile build-fuzz/obj $SRCS
for t in tum_list associations trajectory detections meta_json; do
  clang++-14 $F -fsanitize=fuzzer fuzz/fuzz_$t.cpp build-fuzz/obj/*.o -o build-fuzz/bin/fuzz_$t -lyaml-cpp -lfmt -lspdlog -lopencv_core -lopencv_imgcodecs -lopencv_imgproc
done
# fuzz_map_file: the map module and what it links (ORB pyramid tables, frame grid, line samples).
MAP_SRCS="map/map_file map/keyframe map/map map/map_point map/map_line map/frame feature/orb_extractor feature/line_extractor aware/feature_quality"
mkdir -p build-fuzz/obj_map
rm -f build-fuzz/obj_map/*.o
compile build-fuzz/obj_map $MAP_SRCS
clang++-14 $F -fsanitize=fuzzer fuzz/fuzz_map_file.cpp build-fuzz/obj/io_errors.o build-fuzz/obj/io_atomic_file.o build-fuzz/obj/io_camera.o build-fuzz/obj_map/*.o -o build-fuzz/bin/fuzz_map_file -lyaml-cpp -lfmt -lspdlog -lopencv_core -lopencv_imgproc -lopencv_calib3d -lopencv_features2d
echo built
