// A detections file (`timestamp class_name score x1 y1 x2 y2`), as `ilslam run --detections` reads it.
#include "dynamic/detections_file.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ilslam;
  const auto file = fuzz::writeInput("detections.txt", data, size);
  fuzz::expectOnlyInputErrors([&] {
    const DetectionsFile d = DetectionsFile::read(file);
    (void)d.at(0.0);
    (void)d.frames();
  });
  return 0;
}
