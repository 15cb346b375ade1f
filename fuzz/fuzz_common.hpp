#pragma once
// Shared by the libFuzzer targets: every parser of ilslam reads a file, so each input is written to a file in a
// per-process folder (in /dev/shm when there is one: no disk traffic per input) and the parser is given its path.
// An InputError is the parser's correct answer to bad input; any other exception escaping is a finding (it means
// a library's raw message reaches the user), as are crashes and sanitizer reports.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <typeinfo>

#include "io/errors.hpp"

// The parsers log each warning (a repeated stamp, a skipped line): at thousands of inputs a second the terminal
// would be the bottleneck. This header is included by exactly one file per target.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  spdlog::set_level(spdlog::level::off);
  return 0;
}

namespace ilslam::fuzz {

inline const std::filesystem::path& workDir() {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec)
                                           ? std::filesystem::path("/dev/shm")
                                           : std::filesystem::temp_directory_path();
    auto d = base / ("ilslam_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::filesystem::path writeInput(const std::string& name, const uint8_t* data, size_t size) {
  const auto p = workDir() / name;
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p;
}

// Runs `parse`; InputError is fine. Another exception aborts (a finding) unless ILSLAM_FUZZ_LENIENT is set in the
// environment or `lenient` is true, in which case each distinct message is printed once and fuzzing goes on (for a
// parser whose messages are known to be unfinished: the findings are listed, the search is not stopped at the first).
template <typename Parse>
void expectOnlyInputErrors(Parse parse, bool lenient = false) {
  static const bool env_lenient = std::getenv("ILSLAM_FUZZ_LENIENT") != nullptr;
  try {
    parse();
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    if (!(lenient || env_lenient)) {
      std::fprintf(stderr, "finding: %s escaped: %s\n", typeid(e).name(), e.what());
      std::abort();
    }
    static std::set<std::string> seen;
    const std::string key = std::string(typeid(e).name()) + ": " + e.what();
    if (seen.size() < 200 && seen.insert(key).second) std::fprintf(stderr, "finding (lenient): %s\n", key.c_str());
  }
}

}  // namespace ilslam::fuzz
