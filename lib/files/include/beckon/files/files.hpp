// Files that are never seen half-written, and scratch folders that clean up after themselves.
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace beckon::files {

class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Writes bytes next to `file`, flushes them to disk (fsync), then renames them over it: a reader
// (or a kill at any moment) sees the old file or the new one, never a mix. Throws FileError
// naming the file.
void write_atomically(const std::filesystem::path& file, std::string_view bytes);

// Where write_atomically-style writers put a file before the rename: next to it, unique to this
// process. Call commit() once it is written and closed.
class PartialFile {
 public:
  explicit PartialFile(std::filesystem::path file);
  ~PartialFile();  // removes the partial file unless committed
  PartialFile(const PartialFile&) = delete;
  PartialFile& operator=(const PartialFile&) = delete;
  const std::filesystem::path& path() const { return partial_; }
  // fsync, then rename over the target. Throws FileError naming the target.
  void commit();

 private:
  std::filesystem::path file_;
  std::filesystem::path partial_;
  bool committed_ = false;
};

// The first of a colon-separated list of folders that holds `name`: how a plugin finds a file it
// ships (its source tree, then the install prefix). nullopt when none does.
std::optional<std::filesystem::path> find_in_folders(std::string_view folders, std::string_view name);

// A new, empty directory under the system's temp dir, removed with everything in it.
class TempDir {
 public:
  explicit TempDir(std::string_view prefix = "beckon");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  // Writes text to a file in this directory (creating its folders) and returns its path.
  std::filesystem::path write(const std::string& name, std::string_view text) const;
  // Leave the directory in place (a failed test's evidence).
  void keep() { keep_ = true; }

 private:
  std::filesystem::path path_;
  bool keep_ = false;
};

}  // namespace beckon::files
