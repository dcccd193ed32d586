#include "beckon/host/registry.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>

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

void Registry::scan(const std::vector<fs::path>& dirs) {
  for (const fs::path& dir : dirs) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir, ec))
      if (entry.path().extension() == ".so") files.push_back(entry.path());
    std::sort(files.begin(), files.end());  // deterministic order for conflicts and listings
    for (const fs::path& f : files) {
      try {
        add_library(f);
      } catch (const LoadError& e) {
        problems_.push_back(e.what());
      }
    }
  }
}

void Registry::add_library(const fs::path& file) {
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(file, ec);
  const fs::path& key = ec ? file : canonical;
  if (std::find(loaded_files_.begin(), loaded_files_.end(), key) != loaded_files_.end()) return;
  std::shared_ptr<const Library> lib = Library::open(key);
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
      conflicts_[name] = "plugin type '" + name + "' is provided by two libraries: " +
                         it->second.library->path().string() + " and " + key.string();
      continue;
    }
    if (conflicts_.count(name)) continue;
    types_[name] = PluginType{lib, t};
  }
}

const PluginType* Registry::find(const std::string& type_name) const {
  if (conflicts_.count(type_name)) return nullptr;
  auto it = types_.find(type_name);
  return it == types_.end() ? nullptr : &it->second;
}

std::string Registry::conflict(const std::string& type_name) const {
  auto it = conflicts_.find(type_name);
  return it == conflicts_.end() ? std::string() : it->second;
}

std::vector<std::string> Registry::nearest(const std::string& name, std::size_t count) const {
  std::vector<std::string> names;
  for (const auto& [type_name, unused] : types_) names.push_back(type_name);
  return text::nearest(name, names, count);
}

}  // namespace beckon::host
