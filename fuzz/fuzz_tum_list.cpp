// rgb.txt / depth.txt: readStampedList on each half of the input, then the two as a sequence folder (association,
// ordering checks, the warnings), as `ilslam run` and `ilslam associate` read them.
#include "fuzz_common.hpp"
#include "io/association.hpp"
#include "io/tum_dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ilslam;
  const size_t half = size / 2;
  const auto folder = fuzz::workDir() / "seq";
  static const bool made = std::filesystem::create_directories(folder) || true;
  (void)made;
  const auto rgb = fuzz::writeInput("seq/rgb.txt", data, half);
  const auto depth = fuzz::writeInput("seq/depth.txt", data + half, size - half);
  fuzz::expectOnlyInputErrors([&] {
    Warnings w;
    const auto a = readStampedList(rgb, &w);
    const auto b = readStampedList(depth, &w);
    (void)formatAssociations(a, b, {}, false);
  });
  fuzz::expectOnlyInputErrors([&] {
    const TumDataset ds = TumDataset::open(folder);
    (void)ds.size();
  });
  return 0;
}
