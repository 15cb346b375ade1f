// A TUM trajectory (`timestamp tx ty tz qx qy qz qw`), as `ilslam eval`, `sim --trajectory` and the ground truth of
// `ilslam run` read it; a trajectory that reads is also evaluated against itself (association, alignment, ATE).
#include "eval/ate.hpp"
#include "fuzz_common.hpp"
#include "io/trajectory_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ilslam;
  const auto file = fuzz::writeInput("trajectory.txt", data, size);
  fuzz::expectOnlyInputErrors([&] {
    Warnings w;
    const Trajectory t = readTrajectory(file, &w);
    if (t.size() < 3) return;
    try {
      (void)computeAte(t, t);
    } catch (const std::invalid_argument&) {  // too few pairs: the documented answer
    }
  });
  return 0;
}
