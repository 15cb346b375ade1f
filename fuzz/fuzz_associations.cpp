// An associations file (`t_rgb rgb/x.png t_depth depth/y.png`), as `ilslam run --associations` and `sim --clock`
// read it.
#include "fuzz_common.hpp"
#include "io/tum_dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ilslam;
  const auto file = fuzz::writeInput("associations.txt", data, size);
  fuzz::expectOnlyInputErrors([&] {
    DatasetOptions o;
    o.associations = file;
    const TumDataset ds = TumDataset::open(fuzz::workDir(), o);
    for (const auto& r : ds.records()) (void)(r.rgb_stamp + r.depth_stamp);
  });
  return 0;
}
