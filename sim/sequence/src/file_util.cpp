// Internal: durable whole-file writes and directory syncs for the sequence writer (POSIX).
#include "file_util.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace marvel::sim::detail {
namespace {
std::string reason(const char* what) { return std::string(what) + ": " + std::strerror(errno); }
}  // namespace

std::string write_file_synced(const std::filesystem::path& path, std::span<const std::byte> bytes,
                              bool sync) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return reason("open");
  std::string failure;
  std::size_t done = 0;
  while (done < bytes.size() && failure.empty()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      failure = reason("write");
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  if (failure.empty() && sync && ::fsync(fd) != 0) failure = reason("fsync");
  if (::close(fd) != 0 && failure.empty()) failure = reason("close");
  if (!failure.empty()) ::unlink(path.c_str());
  return failure;
}

std::string sync_directory(const std::filesystem::path& directory) {
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return reason("open directory");
  std::string failure;
  if (::fsync(fd) != 0) failure = reason("fsync directory");
  ::close(fd);
  return failure;
}

}  // namespace marvel::sim::detail
