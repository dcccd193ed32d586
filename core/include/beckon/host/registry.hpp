// Finding plugin libraries, checking their ABI and reading their descriptors.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "beckon/plugin_abi.h"

namespace beckon::host {

class LoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One dlopen'ed plugin library. Shared by every instance it made, so it is closed only after the
// last of them is destroyed.
class Library {
 public:
  // Opens with RTLD_NOW | RTLD_LOCAL and checks magic, size and ABI version; throws LoadError
  // naming the file and, for a version mismatch, both versions.
  static std::shared_ptr<const Library> open(const std::filesystem::path& file);
  ~Library();
  Library(const Library&) = delete;
  Library& operator=(const Library&) = delete;

  const std::filesystem::path& path() const { return path_; }
  const beckon_library_desc& descriptor() const { return *descriptor_; }

  // Only open() can make the key, so only open() constructs (through make_shared).
  class Key {
    friend class Library;
    Key() = default;
  };
  Library(Key, std::filesystem::path path, void* handle, const beckon_library_desc* d)
      : path_(std::move(path)), handle_(handle), descriptor_(d) {}

 private:
  std::filesystem::path path_;
  void* handle_;
  const beckon_library_desc* descriptor_;
};

struct PluginType {
  std::shared_ptr<const Library> library;
  const beckon_type_desc* desc = nullptr;
};

std::string_view kind_name(beckon_kind kind);
std::string_view param_type_name(beckon_param_type type);

class Registry {
 public:
  // BECKON_PLUGIN_PATH (colon-separated), then <exe dir>/../lib/beckon/plugins (the build tree
  // and the install prefix share this layout), then the configured install prefix.
  static std::vector<std::filesystem::path> default_search_path();

  // Load every lib*.so in the directories; libraries that fail to load are listed in problems().
  void scan(const std::vector<std::filesystem::path>& dirs);
  // Add one library; throws LoadError if it does not load or checks fail.
  void add_library(const std::filesystem::path& file);

  // nullptr when unknown or when two libraries claim the name (see conflict()).
  const PluginType* find(const std::string& type_name) const;
  // Non-empty when two libraries claim type_name: a message naming both files.
  std::string conflict(const std::string& type_name) const;
  // Known type names closest to name (edit distance), best first.
  std::vector<std::string> nearest(const std::string& name, std::size_t count = 3) const;

  const std::map<std::string, PluginType>& types() const { return types_; }
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::map<std::string, PluginType> types_;
  std::map<std::string, std::string> conflicts_;
  std::vector<std::string> problems_;
  std::vector<std::filesystem::path> loaded_files_;
};

}  // namespace beckon::host
