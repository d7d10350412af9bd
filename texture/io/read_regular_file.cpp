#include "texture/io/read_regular_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace io {
namespace {

std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  return "not a regular file";
}

ReadFileResult failure(ReadFileStatus status, std::string message) {
  ReadFileResult r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

}  // namespace

ReadFileResult read_regular_file(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    const int err = errno;
    return failure(err == ENOENT || err == ENOTDIR ? ReadFileStatus::kNotFound : ReadFileStatus::kReadError,
                   std::strerror(err));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    return failure(ReadFileStatus::kReadError, std::strerror(err));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return failure(ReadFileStatus::kNotRegular, "is " + kind_of(st.st_mode) + ", not a regular file");
  }
  ReadFileResult r;
  r.bytes.resize(static_cast<size_t>(st.st_size));
  size_t have = 0;
  unsigned char more[4096];  // past st_size: the file grew while being read
  for (;;) {
    const bool into_more = have == r.bytes.size();
    const ssize_t got = into_more ? ::read(fd, more, sizeof more) : ::read(fd, r.bytes.data() + have, r.bytes.size() - have);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) {
      const int err = errno;
      ::close(fd);
      return failure(ReadFileStatus::kReadError, std::strerror(err));
    }
    if (got == 0) break;
    if (into_more) r.bytes.insert(r.bytes.end(), more, more + got);
    have += static_cast<size_t>(got);
  }
  ::close(fd);
  r.bytes.resize(have);
  return r;
}

}  // namespace io
