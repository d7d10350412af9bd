#pragma once
// Output files that never overwrite an input and never replace a file without permission.
#include <filesystem>
#include <string>
#include <vector>

namespace io {

struct OutputPolicy {
  bool replace = false;                           // --force: an existing output may be replaced
  std::vector<std::filesystem::path> protected_;  // never written, under any spelling: the input
                                                  // model and every file it named that was read
};

// The same file: same device and inode (symlinks followed, so "./a", "dir/../a", a symlink
// and a hard link all match). False when either does not exist.
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

// Throws mesh::InvalidInput when `target` is one of policy.protected_ ("... is the input"),
// or exists and policy.replace is off ("... exists (use --force to replace it)"). `what`
// names the caller in the message.
void check_output(const std::filesystem::path& target, const OutputPolicy& policy, const std::string& what);

// Moves the finished temporary file `temp` (same folder) to `target`. Without
// policy.replace the move fails when `target` exists at that moment (renameat2 with
// RENAME_NOREPLACE, or link + unlink where the file system lacks it), so a file created
// there while texflat ran is not replaced; with it, the target is checked against the
// protected files again right before the rename. Throws mesh::InvalidInput (target exists
// or is protected) or mesh::IoError; `temp` is left for the caller to remove on failure.
void publish_file(const std::filesystem::path& temp, const std::filesystem::path& target, const OutputPolicy& policy,
                  const std::string& what);

// A new file beside `target` (".<name>.tmp-<pid>-<k>", created with O_EXCL, so never an
// existing file or a symlink) holding `bytes`; its path. Throws mesh::IoError.
std::filesystem::path write_temporary(const std::filesystem::path& target, const std::string& bytes,
                                      const std::string& what);

// check_output, write_temporary, publish_file: one file written atomically under `policy`.
void write_file_safely(const std::filesystem::path& target, const std::string& bytes, const OutputPolicy& policy,
                       const std::string& what);

}  // namespace io
