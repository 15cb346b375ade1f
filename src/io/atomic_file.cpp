#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "io/errors.hpp"

namespace ilslam {
namespace fs = std::filesystem;

void writeFileAtomically(const fs::path& file, const std::string& text) {
  if (file.empty()) throw std::runtime_error("cannot write a file with an empty name");
  if (file.has_parent_path()) fs::create_directories(file.parent_path());
  // A fixed name (not one per process): an interrupted write leaves at most one stale FILE.tmp, replaced next time.
  const fs::path tmp = file.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(locate(tmp, 0, std::string("cannot open for writing: ") + std::strerror(errno)));
  auto fail = [&](const char* what) {
    const std::string reason = std::strerror(errno);
    ::close(fd);
    std::error_code ec;
    fs::remove(tmp, ec);
    throw std::runtime_error(locate(file, 0, std::string(what) + ": " + reason));
  };
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;  // a signal (e.g. the SIGINT that ends a run) is not a write error
    if (n <= 0) fail("write failed (disk full?)");
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) {
    const std::string reason = std::strerror(errno);
    std::error_code ec;
    fs::remove(tmp, ec);
    throw std::runtime_error(locate(file, 0, "write failed: " + reason));
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw std::runtime_error(locate(file, 0, "cannot replace the file: " + ec.message()));
  }
}

}  // namespace ilslam
