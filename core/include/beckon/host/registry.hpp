// Finding plugin libraries, checking their ABI and reading their descriptors.
#pragma once

#include <filesystem>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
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

// Plugin types by name, and the libraries that provide them.
//
// A registry made by on_search_path() loads nothing up front: find() resolves a type to its
// library through an index of every lib*.so on the search path, and loads only that library.
// The index (file, size, mtime -> type names, or why the file does not load) is kept in a cache
// file, as GStreamer keeps its registry, so a deployment maps only the plugins it names; a library
// is opened to be indexed only when it is new or has changed. scan() and add_library() load at
// once, as `beckon plugins` and the tests need.
class Registry {
 public:
  // An empty registry; add libraries with scan() or add_library().
  Registry() = default;
  // Lazy over default_search_path(), with the index cached in cache_file() (if it can be
  // written; otherwise indexed anew each time).
  static Registry on_search_path();
  // Lazy over dirs, with the index cached in cache (empty: no cache file).
  Registry(std::vector<std::filesystem::path> dirs, std::filesystem::path cache);

  // BECKON_PLUGIN_PATH (colon-separated), then <exe dir>/../lib/beckon/plugins (the build tree
  // and the install prefix share this layout), then the configured install prefix.
  static std::vector<std::filesystem::path> default_search_path();
  // $BECKON_REGISTRY (set but empty: no cache), else $XDG_CACHE_HOME/beckon/registry.json, else
  // ~/.cache/beckon/registry.json.
  static std::filesystem::path cache_file();

  // Load every lib*.so in the directories; libraries that fail to load are listed in problems().
  void scan(const std::vector<std::filesystem::path>& dirs);
  // Load every library on this registry's search path (its lazy folders).
  void load_all();
  // Add one library; throws LoadError if it does not load or checks fail.
  void add_library(const std::filesystem::path& file);

  // nullptr when unknown or when two libraries claim the name (see conflict()). Loads the type's
  // library if it is not loaded yet.
  const PluginType* find(const std::string& type_name) const;
  // Non-empty when two libraries claim type_name: a message naming both files.
  std::string conflict(const std::string& type_name) const;
  // Known type names closest to name (edit distance), best first.
  std::vector<std::string> nearest(const std::string& name, std::size_t count = 3) const;

  // The types of the libraries loaded so far.
  const std::map<std::string, PluginType>& types() const { return types_; }
  // Libraries that did not load, each with its file and why.
  const std::vector<std::string>& problems() const { return problems_; }
  // The library files loaded so far, in load order.
  const std::vector<std::filesystem::path>& loaded_files() const { return loaded_files_; }

 private:
  // One library file of the search path, as indexed.
  struct Indexed {
    std::filesystem::path file;
    std::int64_t mtime_ns = 0;
    std::uintmax_t size = 0;
    std::vector<std::string> types;
    std::string error;  // why it does not load; empty when it does
  };

  void add_loaded(const std::filesystem::path& key, std::shared_ptr<const Library> lib) const;
  // Builds the index of the lazy folders once (reading and updating the cache).
  const std::vector<Indexed>& index() const;
  // The cache's entries by file; nullopt when there is none, or one of another beckon.
  static std::optional<std::map<std::string, Indexed>> read_cache(const std::filesystem::path& cache);
  static void write_cache(const std::filesystem::path& cache, const std::vector<Indexed>& libraries);
  // Opens a new or changed library once to list its types (or why it is no plugin).
  static Indexed index_library(const std::filesystem::path& file, std::int64_t mtime_ns, std::uintmax_t size);
  // The library an indexed type lives in, or a conflict between two; nullopt for an unknown name.
  const Indexed* indexed_library(const std::string& type_name, std::string* conflict) const;

  std::vector<std::filesystem::path> lazy_dirs_;
  std::filesystem::path cache_;
  // Resolving a name loads its library: the registry's contents grow behind const find().
  mutable std::optional<std::vector<Indexed>> index_;
  mutable std::map<std::string, PluginType> types_;
  mutable std::map<std::string, std::string> conflicts_;
  mutable std::vector<std::string> problems_;
  mutable std::vector<std::filesystem::path> loaded_files_;
};

}  // namespace beckon::host
