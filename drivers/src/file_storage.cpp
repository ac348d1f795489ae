// Directory-backed storage with write-temp, fsync, rename, fsync-directory replacement.
#include "marvel/drivers/file_storage.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>

namespace marvel::drivers {
namespace {

hal::Error error_from_errno(int err) {
  switch (err) {
    case ENOENT: return hal::Error::not_found;
    case ENOSPC:
    case EDQUOT: return hal::Error::no_space;
    default: return hal::Error::io_error;
  }
}

// Closes a descriptor when it goes out of scope.
class Fd {
 public:
  explicit Fd(int fd) noexcept : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  [[nodiscard]] int get() const noexcept { return fd_; }
  int release() noexcept {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }

 private:
  int fd_;
};

bool write_all(int fd, std::span<const std::byte> data) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

hal::Result<FileStorage> FileStorage::open(std::string directory) {
  if (directory.empty()) return std::unexpected(hal::Error::invalid_argument);
  if (::mkdir(directory.c_str(), 0755) != 0 && errno != EEXIST) {
    return std::unexpected(hal::Error::io_error);
  }
  struct stat st {};
  if (::stat(directory.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    return std::unexpected(hal::Error::io_error);
  }
  return FileStorage(std::move(directory));
}

std::string FileStorage::path_of(std::string_view name) const {
  std::string path = directory_;
  path += '/';
  path += name;
  return path;
}

hal::Result<void> FileStorage::replace(std::string_view name, std::span<const std::byte> data) {
  if (!hal::is_valid_blob_name(name)) return std::unexpected(hal::Error::invalid_argument);
  const std::string final_path = path_of(name);
  std::string temp_path = directory_ + "/." + std::string(name) + ".tmp";
  Fd fd(::open(temp_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
  if (fd.get() < 0) return std::unexpected(error_from_errno(errno));
  if (!write_all(fd.get(), data) || ::fsync(fd.get()) != 0) {
    const int err = errno;
    ::unlink(temp_path.c_str());
    return std::unexpected(error_from_errno(err));
  }
  if (::close(fd.release()) != 0) {
    ::unlink(temp_path.c_str());
    return std::unexpected(hal::Error::io_error);
  }
  if (::rename(temp_path.c_str(), final_path.c_str()) != 0) {
    const int err = errno;
    ::unlink(temp_path.c_str());
    return std::unexpected(error_from_errno(err));
  }
  Fd dir(::open(directory_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (dir.get() < 0 || ::fsync(dir.get()) != 0) return std::unexpected(hal::Error::io_error);
  return {};
}

hal::Result<std::size_t> FileStorage::size(std::string_view name) const {
  if (!hal::is_valid_blob_name(name)) return std::unexpected(hal::Error::invalid_argument);
  struct stat st {};
  if (::stat(path_of(name).c_str(), &st) != 0) return std::unexpected(error_from_errno(errno));
  if (!S_ISREG(st.st_mode)) return std::unexpected(hal::Error::io_error);
  return static_cast<std::size_t>(st.st_size);
}

hal::Result<std::size_t> FileStorage::read(std::string_view name, std::span<std::byte> out) const {
  if (!hal::is_valid_blob_name(name)) return std::unexpected(hal::Error::invalid_argument);
  Fd fd(::open(path_of(name).c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) return std::unexpected(error_from_errno(errno));
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) return std::unexpected(hal::Error::io_error);
  const auto total = static_cast<std::size_t>(st.st_size);
  if (total > out.size()) return std::unexpected(hal::Error::no_space);
  std::size_t done = 0;
  while (done < total) {
    const ssize_t n = ::read(fd.get(), out.data() + done, total - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return std::unexpected(hal::Error::io_error);
    }
    if (n == 0) break;  // File shrank under us; report what is there.
    done += static_cast<std::size_t>(n);
  }
  return done;
}

hal::Result<void> FileStorage::remove(std::string_view name) {
  if (!hal::is_valid_blob_name(name)) return std::unexpected(hal::Error::invalid_argument);
  if (::unlink(path_of(name).c_str()) != 0 && errno != ENOENT) {
    return std::unexpected(hal::Error::io_error);
  }
  return {};
}

}  // namespace marvel::drivers
