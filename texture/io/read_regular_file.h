#pragma once
// Reading a whole input file, refusing anything but a regular file.
#include <filesystem>
#include <string>
#include <vector>

namespace io {

enum class ReadFileStatus {
  kOk,
  kNotFound,    // no such file (or a path through a missing folder)
  kNotRegular,  // a directory, FIFO, socket or device: never read, never waited on
  kReadError,   // opening or reading failed (permissions, EIO)
};

struct ReadFileResult {
  ReadFileStatus status = ReadFileStatus::kOk;
  std::vector<unsigned char> bytes;  // the whole file when kOk
  std::string message;               // why not, e.g. "is a FIFO, not a regular file"
};

// Opens `path` without blocking (O_NONBLOCK: opening a FIFO with no writer would wait forever),
// checks on the open descriptor that it is a regular file (so no swap between a check and the
// open can slip a device in), then reads it whole. Symlinks are followed.
ReadFileResult read_regular_file(const std::filesystem::path& path);

}  // namespace io
