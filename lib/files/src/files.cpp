#include "beckon/files/files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>

namespace beckon::files {
namespace fs = std::filesystem;

namespace {

std::string error_text() { return std::strerror(errno); }

// fsync a file by name (after its writer closed it).
void sync_file(const fs::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw FileError(file.string() + ": cannot open to sync: " + error_text());
  const bool synced = ::fsync(fd) == 0;
  const std::string why = synced ? "" : error_text();
  ::close(fd);
  if (!synced) throw FileError(file.string() + ": cannot write (fsync: " + why + ")");
}

std::atomic<unsigned> temp_counter{0};

}  // namespace

PartialFile::PartialFile(fs::path file)
    : file_(std::move(file)), partial_(fs::path(file_).concat(".part-" + std::to_string(::getpid()))) {}

PartialFile::~PartialFile() {
  if (committed_) return;
  std::error_code ec;
  fs::remove(partial_, ec);
}

void PartialFile::commit() {
  sync_file(partial_);
  std::error_code ec;
  fs::rename(partial_, file_, ec);
  if (ec) throw FileError(file_.string() + ": cannot write (" + ec.message() + ")");
  committed_ = true;
}

void write_atomically(const fs::path& file, std::string_view bytes) {
  PartialFile partial(file);
  {
    std::ofstream out(partial.path(), std::ios::binary | std::ios::trunc);
    if (!out) throw FileError(partial.path().string() + ": cannot write: " + error_text());
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw FileError(partial.path().string() + ": cannot write (disk full?)");
  }
  partial.commit();
}

TempDir::TempDir(std::string_view prefix) {
  for (;;) {
    path_ = fs::temp_directory_path() /
            (std::string(prefix) + "-" + std::to_string(::getpid()) + "-" + std::to_string(temp_counter++));
    std::error_code ec;
    if (fs::create_directory(path_, ec)) return;  // false: it exists (a dead process's), try the next
    if (ec) throw FileError(path_.string() + ": cannot create: " + ec.message());
  }
}

TempDir::~TempDir() {
  if (keep_) return;
  std::error_code ec;
  fs::remove_all(path_, ec);
}

fs::path TempDir::write(const std::string& name, std::string_view text) const {
  const fs::path file = path_ / name;
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!out) throw FileError(file.string() + ": cannot write");
  return file;
}

std::optional<fs::path> find_in_folders(std::string_view folders, std::string_view name) {
  const std::string list(folders);
  for (std::size_t start = 0; start <= list.size();) {
    const std::size_t end = std::min(list.find(':', start), list.size());
    if (end > start) {
      const fs::path candidate = fs::path(list.substr(start, end - start)) / std::string(name);
      std::error_code ec;
      if (fs::exists(candidate, ec)) return candidate;
    }
    start = end + 1;
  }
  return std::nullopt;
}

}  // namespace beckon::files
