#include "texture/io/safe_output.h"

#include <fcntl.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

#include "seams/mesh/errors.h"

namespace io {
namespace {

[[noreturn]] void refuse(const std::string& what, const std::filesystem::path& target, const std::string& why) {
  throw mesh::InvalidInput(what + ": " + target.string() + ": " + why);
}

void check_not_protected(const std::filesystem::path& target, const OutputPolicy& policy, const std::string& what) {
  for (const std::filesystem::path& p : policy.protected_)
    if (same_file(target, p))
      refuse(what, target, "is the input " + p.filename().string() + " (or a file it uses); it is never written");
}

// rename() that fails with EEXIST when `to` exists.
int rename_no_replace(const std::filesystem::path& from, const std::filesystem::path& to) {
#ifdef RENAME_NOREPLACE
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return 0;
  if (errno != EINVAL && errno != ENOSYS) return -1;
#endif
  // The file system cannot: link() never replaces either.
  if (::link(from.c_str(), to.c_str()) != 0) return -1;
  ::unlink(from.c_str());
  return 0;
}

}  // namespace

std::filesystem::path write_temporary(const std::filesystem::path& target, const std::string& bytes, const std::string& what) {
  static std::atomic<int> counter{0};
  const std::filesystem::path folder = target.parent_path().empty() ? std::filesystem::path(".") : target.parent_path();
  const std::filesystem::path tmp = folder / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                                 std::to_string(counter++));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) throw mesh::IoError(what + ": cannot create " + tmp.string() + ": " + std::strerror(errno));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw mesh::IoError(what + ": write error on " + tmp.string() + ": " + std::strerror(err));
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw mesh::IoError(what + ": write error on " + tmp.string() + ": " + std::strerror(err));
  }
  return tmp;
}

void write_file_safely(const std::filesystem::path& target, const std::string& bytes, const OutputPolicy& policy,
                       const std::string& what) {
  check_output(target, policy, what);
  const std::filesystem::path tmp = write_temporary(target, bytes, what);
  try {
    publish_file(tmp, target, policy, what);
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
}

bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  struct stat sa {}, sb {};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void check_output(const std::filesystem::path& target, const OutputPolicy& policy, const std::string& what) {
  check_not_protected(target, policy, what);
  struct stat st {};
  if (!policy.replace && ::lstat(target.c_str(), &st) == 0) refuse(what, target, "exists (use --force to replace it)");
}

void publish_file(const std::filesystem::path& temp, const std::filesystem::path& target, const OutputPolicy& policy,
                  const std::string& what) {
  check_not_protected(target, policy, what);
  if (policy.replace) {
    if (::rename(temp.c_str(), target.c_str()) != 0)
      throw mesh::IoError(what + ": cannot rename " + temp.string() + " to " + target.string() + ": " + std::strerror(errno));
    return;
  }
  if (rename_no_replace(temp, target) == 0) return;
  if (errno == EEXIST) refuse(what, target, "appeared while texflat ran (use --force to replace it)");
  throw mesh::IoError(what + ": cannot rename " + temp.string() + " to " + target.string() + ": " + std::strerror(errno));
}

}  // namespace io
