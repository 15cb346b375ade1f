// A sim sequence's meta.json, as `ilslam run --camera auto` reads it for the camera.
#include "fuzz_common.hpp"
#include "io/sim_meta.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ilslam;
  const auto file = fuzz::writeInput("meta.json", data, size);
  fuzz::expectOnlyInputErrors([&] {
    if (auto camera = readSimMetaCamera(file)) camera->validate();
  });
  return 0;
}
