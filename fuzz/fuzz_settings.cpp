// A settings YAML file, as `ilslam run --settings` reads it (SystemSettings::load: camera, ORB-SLAM keys, every
// module's map). Lenient by default while the settings module is being rewritten (issue 18): foreign exceptions
// (yaml-cpp's) are listed, not fatal; ILSLAM_FUZZ_STRICT=1 makes them fatal. Crashes and sanitizer reports always are.
#include <cstdlib>

#include "fuzz_common.hpp"
#include "ilslam/system.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ilslam;
  static const bool strict = std::getenv("ILSLAM_FUZZ_STRICT") != nullptr;
  const auto file = fuzz::writeInput("settings.yaml", data, size);
  fuzz::expectOnlyInputErrors(
      [&] {
        const SystemSettings s = SystemSettings::load(file);
        (void)s.toYaml();
      },
      !strict);
  return 0;
}
