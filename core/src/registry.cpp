#include "beckon/host/registry.hpp"

#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "beckon/files/files.hpp"
#include "beckon/json.hpp"
#include "beckon/text/format.hpp"

#ifndef BECKON_INSTALL_PLUGIN_DIR
#define BECKON_INSTALL_PLUGIN_DIR "/usr/local/lib/beckon/plugins"
#endif

namespace beckon::host {
namespace fs = std::filesystem;

std::shared_ptr<const Library> Library::open(const fs::path& file) {
  const std::string where = file.string();
  void* handle = dlopen(where.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    throw LoadError(where + ": cannot load: " + (why ? why : "unknown dlopen error"));
  }
  // From here the handle is closed on every failure path.
  auto close = [handle] { dlclose(handle); };
  dlerror();
  auto entry = reinterpret_cast<beckon_entry_fn>(dlsym(handle, BECKON_ENTRY_SYMBOL));
  if (!entry) {
    close();
    throw LoadError(where + ": not a beckon plugin: no '" BECKON_ENTRY_SYMBOL "' entry function");
  }
  const beckon_library_desc* d = entry();
  auto fail = [&](const std::string& what) {
    close();
    throw LoadError(where + ": " + what);
  };
  if (!d) fail("entry function returned no descriptor");
  if (d->magic != BECKON_ABI_MAGIC) fail("not a beckon plugin descriptor (bad magic value)");
  std::ostringstream versions;
  versions << "plugin ABI " << d->abi_major << "." << d->abi_minor << ", host ABI " << BECKON_ABI_MAJOR
           << "." << BECKON_ABI_MINOR;
  if (d->abi_major != BECKON_ABI_MAJOR) fail("ABI major version differs (" + versions.str() + ")");
  if (d->abi_minor > BECKON_ABI_MINOR)
    fail("ABI minor version is newer than this host (" + versions.str() + "); update beckon");
  if (d->size < sizeof(beckon_library_desc))
    fail("descriptor too small (" + std::to_string(d->size) + " bytes, expected at least " +
         std::to_string(sizeof(beckon_library_desc)) + ")");
  if (d->n_types > 0 && !d->types) fail("descriptor lists types but has no type table");
  return std::make_shared<const Library>(Key(), file, handle, d);
}

Library::~Library() { dlclose(handle_); }

std::string_view kind_name(beckon_kind kind) {
  switch (kind) {
    case BECKON_KIND_SENSOR: return "sensor";
    case BECKON_KIND_RECOGNIZER: return "recognizer";
    case BECKON_KIND_FUSION: return "fusion";
    case BECKON_KIND_BACKEND: return "backend";
    case BECKON_KIND_OUTPUT: return "output";
  }
  return "unknown";
}

std::string_view param_type_name(beckon_param_type type) {
  switch (type) {
    case BECKON_PARAM_BOOL: return "bool";
    case BECKON_PARAM_INT: return "int";
    case BECKON_PARAM_DOUBLE: return "double";
    case BECKON_PARAM_STRING: return "string";
    case BECKON_PARAM_PATH: return "path";
    case BECKON_PARAM_LIST: return "list";
    case BECKON_PARAM_MAP: return "map";
  }
  return "unknown";
}

std::vector<fs::path> Registry::default_search_path() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("BECKON_PLUGIN_PATH")) {
    std::stringstream ss(env);
    std::string item;
    while (std::getline(ss, item, ':'))
      if (!item.empty()) dirs.emplace_back(item);
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path().parent_path() / "lib" / "beckon" / "plugins");
  dirs.emplace_back(BECKON_INSTALL_PLUGIN_DIR);
  return dirs;
}

namespace {

// The .so files of the folders, each folder's sorted by name: the order that decides which of
// two libraries claiming a type is named first.
std::vector<fs::path> libraries_in(const std::vector<fs::path>& dirs) {
  std::vector<fs::path> out;
  for (const fs::path& dir : dirs) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir, ec))
      if (entry.path().extension() == ".so") files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    out.insert(out.end(), files.begin(), files.end());
  }
  return out;
}

fs::path canonical_or_same(const fs::path& file) {
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(file, ec);
  return ec ? file : canonical;
}

std::string conflict_message(const std::string& name, const fs::path& first, const fs::path& second) {
  return "plugin type '" + name + "' is provided by two libraries: " + first.string() + " and " + second.string();
}

// The cache belongs to one host ABI: what loads (and why not) depends on it.
std::string cache_stamp() {
  return "beckon " BECKON_VERSION ", ABI " + std::to_string(BECKON_ABI_MAJOR) + "." + std::to_string(BECKON_ABI_MINOR);
}

}  // namespace

Registry::Registry(std::vector<fs::path> dirs, fs::path cache) : lazy_dirs_(std::move(dirs)), cache_(std::move(cache)) {}

Registry Registry::on_search_path() { return Registry(default_search_path(), cache_file()); }

fs::path Registry::cache_file() {
  if (const char* env = std::getenv("BECKON_REGISTRY")) return env;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return fs::path(xdg) / "beckon" / "registry.json";
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".cache" / "beckon" / "registry.json";
  return {};
}

void Registry::scan(const std::vector<fs::path>& dirs) {
  for (const fs::path& f : libraries_in(dirs)) {
    try {
      add_library(f);
    } catch (const LoadError& e) {
      problems_.push_back(e.what());
    }
  }
}

void Registry::load_all() {
  for (const Indexed& lib : index()) {
    if (!lib.error.empty()) continue;  // already among problems()
    try {
      add_library(lib.file);
    } catch (const LoadError& e) {
      problems_.push_back(e.what());  // it changed since it was indexed
    }
  }
}

void Registry::add_library(const fs::path& file) {
  const fs::path key = canonical_or_same(file);
  if (std::find(loaded_files_.begin(), loaded_files_.end(), key) != loaded_files_.end()) return;
  add_loaded(key, Library::open(key));
}

void Registry::add_loaded(const fs::path& key, std::shared_ptr<const Library> lib) const {
  loaded_files_.push_back(key);
  const beckon_library_desc& d = lib->descriptor();
  for (std::uint32_t i = 0; i < d.n_types; ++i) {
    const beckon_type_desc* t = &d.types[i];
    if (!t->name) {
      problems_.push_back(key.string() + ": type #" + std::to_string(i) + " has no name");
      continue;
    }
    const std::string name = t->name;
    if (auto it = types_.find(name); it != types_.end()) {
      conflicts_[name] = conflict_message(name, it->second.library->path(), key);
      continue;
    }
    if (conflicts_.count(name)) continue;
    types_[name] = PluginType{lib, t};
  }
}

std::optional<std::map<std::string, Registry::Indexed>> Registry::read_cache(const fs::path& cache) {
  std::ifstream in(cache);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  try {
    const Json j = json::parse(text.str());
    if (json::to_string(json::at(j, "host")) != cache_stamp()) return std::nullopt;
    std::map<std::string, Indexed> cached;
    for (const Json& e : json::to_array(json::at(j, "libraries"))) {
      Indexed lib{json::to_string(json::at(e, "file")), json::to_int(json::at(e, "mtime_ns")),
                  static_cast<std::uintmax_t>(json::to_int(json::at(e, "size"))), {}, json::to_string(json::at(e, "error"))};
      for (const Json& t : json::to_array(json::at(e, "types"))) lib.types.push_back(json::to_string(t));
      cached[lib.file.string()] = std::move(lib);
    }
    return cached;
  } catch (const JsonError&) {
    return std::nullopt;  // a cache this beckon cannot read: index anew
  }
}

void Registry::write_cache(const fs::path& cache, const std::vector<Indexed>& libraries) {
  Json entries = Json::array();
  for (const Indexed& lib : libraries) {
    Json e = Json::object();
    e["file"] = Json(lib.file.string());
    e["mtime_ns"] = Json(static_cast<long long>(lib.mtime_ns));
    e["size"] = Json(static_cast<long long>(lib.size));
    Json types = Json::array();
    for (const std::string& t : lib.types) types.push_back(Json(t));
    e["types"] = std::move(types);
    e["error"] = Json(lib.error);
    entries.push_back(std::move(e));
  }
  Json j = Json::object();
  j["host"] = Json(cache_stamp());
  j["libraries"] = std::move(entries);
  try {
    std::error_code ec;
    fs::create_directories(cache.parent_path(), ec);
    files::write_atomically(cache, json::dump(j) + "\n");
  } catch (const files::FileError&) {
    // An unwritable cache only costs the next run this indexing again.
  }
}

Registry::Indexed Registry::index_library(const fs::path& file, std::int64_t mtime_ns, std::uintmax_t size) {
  // The library is closed again at the end unless something keeps it (a type in use).
  Indexed lib{file, mtime_ns, size, {}, {}};
  try {
    const std::shared_ptr<const Library> opened = Library::open(file);
    const beckon_library_desc& d = opened->descriptor();
    for (std::uint32_t i = 0; i < d.n_types; ++i)
      if (d.types[i].name) lib.types.emplace_back(d.types[i].name);
  } catch (const LoadError& e) {
    lib.error = e.what();
  }
  return lib;
}

const std::vector<Registry::Indexed>& Registry::index() const {
  if (index_) return *index_;
  index_.emplace();
  std::optional<std::map<std::string, Indexed>> from_cache;
  if (!cache_.empty()) from_cache = read_cache(cache_);
  bool changed = !from_cache;
  std::map<std::string, Indexed> cached = from_cache.value_or(std::map<std::string, Indexed>{});
  for (const fs::path& found : libraries_in(lazy_dirs_)) {
    const fs::path file = canonical_or_same(found);
    struct stat st {};
    if (::stat(file.c_str(), &st) != 0) continue;
    const std::uintmax_t size = static_cast<std::uintmax_t>(st.st_size);
    const std::int64_t mtime_ns = std::int64_t{st.st_mtim.tv_sec} * 1'000'000'000 + st.st_mtim.tv_nsec;
    const auto it = cached.find(file.string());
    if (it != cached.end() && it->second.mtime_ns == mtime_ns && it->second.size == size) {
      index_->push_back(it->second);
    } else {
      index_->push_back(index_library(file, mtime_ns, size));
      changed = true;
    }
    cached.erase(file.string());
  }
  for (const Indexed& lib : *index_)
    if (!lib.error.empty()) problems_.push_back(lib.error);
  // The cache keeps entries of files outside these folders (other search paths share the cache)
  // while those files exist.
  std::vector<Indexed> keep = *index_;
  for (auto& [name, lib] : cached) {
    std::error_code ec;
    if (fs::exists(lib.file, ec)) keep.push_back(std::move(lib));
    else changed = true;
  }
  if (changed && !cache_.empty()) write_cache(cache_, keep);
  return *index_;
}

const Registry::Indexed* Registry::indexed_library(const std::string& type_name, std::string* conflict) const {
  const Indexed* first = nullptr;
  for (const Indexed& lib : index()) {
    if (std::find(lib.types.begin(), lib.types.end(), type_name) == lib.types.end()) continue;
    if (!first) {
      first = &lib;
      continue;
    }
    if (conflict) *conflict = conflict_message(type_name, first->file, lib.file);
    return nullptr;
  }
  return first;
}

const PluginType* Registry::find(const std::string& type_name) const {
  if (conflicts_.count(type_name)) return nullptr;
  if (auto it = types_.find(type_name); it != types_.end()) return &it->second;
  if (lazy_dirs_.empty()) return nullptr;
  std::string conflict;
  const Indexed* lib = indexed_library(type_name, &conflict);
  if (!conflict.empty()) {
    conflicts_[type_name] = conflict;
    return nullptr;
  }
  if (!lib || std::find(loaded_files_.begin(), loaded_files_.end(), lib->file) != loaded_files_.end()) return nullptr;
  try {
    add_loaded(lib->file, Library::open(lib->file));
  } catch (const LoadError& e) {
    problems_.push_back(e.what());  // it changed since it was indexed
    return nullptr;
  }
  const auto it = types_.find(type_name);
  return it == types_.end() || conflicts_.count(type_name) ? nullptr : &it->second;
}

std::string Registry::conflict(const std::string& type_name) const {
  if (!conflicts_.count(type_name) && !lazy_dirs_.empty()) find(type_name);
  auto it = conflicts_.find(type_name);
  return it == conflicts_.end() ? std::string() : it->second;
}

std::vector<std::string> Registry::nearest(const std::string& name, std::size_t count) const {
  std::set<std::string> names;
  for (const auto& [type_name, unused] : types_) names.insert(type_name);
  if (!lazy_dirs_.empty())
    for (const Indexed& lib : index()) names.insert(lib.types.begin(), lib.types.end());
  return text::nearest(name, std::vector<std::string>(names.begin(), names.end()), count);
}

}  // namespace beckon::host
