// Loading plugin libraries: descriptors, ABI checks, broken libraries, duplicate types, and a
// plugin whose constructor throws.
#include <cmath>
#include <fcntl.h>
#include <sys/stat.h>

#include <cstring>
#include <fstream>

#include "beckon/host/registry.hpp"
#include "beckon/host/runtime.hpp"
#include "test_util.hpp"

namespace beckon::test {
namespace {

using host::LoadError;

// The LoadError message of a library that must not load.
std::string load_error(const fs::path& file) {
  try {
    host::Library::open(file);
  } catch (const LoadError& e) {
    return e.what();
  }
  ADD_FAILURE() << file << " loaded, but it should have been refused";
  return {};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(Loader, GoodPluginDescriptor) {
  const auto lib = host::Library::open(plugin_file("good"));
  ASSERT_NE(lib, nullptr);
  EXPECT_EQ(lib->path(), plugin_file("good"));
  const beckon_library_desc& d = lib->descriptor();
  EXPECT_EQ(d.magic, BECKON_ABI_MAGIC);
  EXPECT_EQ(d.abi_major, BECKON_ABI_MAJOR);
  EXPECT_EQ(d.abi_minor, BECKON_ABI_MINOR);
  EXPECT_GE(d.size, sizeof(beckon_library_desc));
  EXPECT_STREQ(d.sdk_version, "2.0.0");  // beckon::kSdkVersion (plugin.hpp)
  ASSERT_EQ(d.n_types, 3u);  // test.good, test.backend and test.busy
  const beckon_type_desc& t = d.types[0];
  EXPECT_STREQ(t.name, "test.good");
  EXPECT_EQ(t.kind, BECKON_KIND_FUSION);
  EXPECT_STREQ(t.version, "1.2.3");
  EXPECT_STREQ(t.license, "Apache-2.0");
  EXPECT_TRUE(t.create && t.destroy && t.transition);

  std::map<std::string, const beckon_param_desc*> params;
  for (std::uint32_t i = 0; i < t.n_params; ++i) params[t.params[i].name] = &t.params[i];
  ASSERT_EQ(params.size(), 9u);
  EXPECT_EQ(params.at("enabled")->type, BECKON_PARAM_BOOL);
  EXPECT_STREQ(params.at("enabled")->default_json, "true");
  const beckon_param_desc& count = *params.at("count");
  EXPECT_EQ(count.type, BECKON_PARAM_INT);
  EXPECT_STREQ(count.default_json, "3");
  EXPECT_EQ(count.min, 0);
  EXPECT_EQ(count.max, 10);
  const beckon_param_desc& gain = *params.at("gain");
  EXPECT_EQ(gain.type, BECKON_PARAM_DOUBLE);
  EXPECT_STREQ(gain.default_json, "0.5");
  EXPECT_STREQ(gain.unit, "m/s");
  const beckon_param_desc& mode = *params.at("mode");
  EXPECT_EQ(mode.type, BECKON_PARAM_STRING);
  ASSERT_NE(mode.allowed, nullptr);
  EXPECT_STREQ(mode.allowed[0], "fast");
  EXPECT_STREQ(mode.allowed[1], "slow");
  EXPECT_EQ(mode.allowed[2], nullptr);
  EXPECT_TRUE(std::isnan(mode.min) && std::isnan(mode.max));
  EXPECT_EQ(params.at("data_file")->type, BECKON_PARAM_PATH);
  EXPECT_EQ(params.at("tags")->type, BECKON_PARAM_LIST);
  EXPECT_STREQ(params.at("tags")->default_json, R"(["a"])");
  EXPECT_EQ(params.at("options")->type, BECKON_PARAM_MAP);
  EXPECT_STREQ(params.at("options")->default_json, "{}");
  const beckon_param_desc& label = *params.at("label");
  EXPECT_TRUE(label.required);
  EXPECT_EQ(label.default_json, nullptr);
  EXPECT_STREQ(label.example_json, R"("hello")");
  EXPECT_EQ(params.at("enabled")->required, 0);

  ASSERT_EQ(t.n_topics, 2u);
  EXPECT_STREQ(t.topics[0].port, "command");
  EXPECT_STREQ(t.topics[0].type_name, "beckon::msg::Intent");
  EXPECT_EQ(t.topics[0].direction, BECKON_READS);
  EXPECT_EQ(t.topics[0].qos, BECKON_QOS_COMMAND);
  EXPECT_STREQ(t.topics[0].default_topic, "test/command");
  EXPECT_STREQ(t.topics[1].port, "out");
  EXPECT_STREQ(t.topics[1].type_name, "std_msgs::msg::dds_::String_");
  EXPECT_EQ(t.topics[1].direction, BECKON_WRITES);
  EXPECT_STREQ(d.types[1].name, "test.backend");
  EXPECT_EQ(d.types[1].kind, BECKON_KIND_BACKEND);
  EXPECT_STREQ(d.types[2].name, "test.busy");
}

TEST(Loader, RegistryFindsTypesAndSuggests) {
  host::Registry registry;
  registry.add_library(plugin_file("good"));
  registry.add_library(plugin_file("good"));  // a second time is a no-op, not a conflict
  const host::PluginType* t = registry.find("test.good");
  ASSERT_NE(t, nullptr);
  EXPECT_STREQ(t->desc->name, "test.good");
  EXPECT_EQ(t->library->path(), plugin_file("good"));
  EXPECT_EQ(registry.conflict("test.good"), "");
  EXPECT_EQ(registry.find("test.nothing"), nullptr);
  const auto near = registry.nearest("test.godo");
  ASSERT_FALSE(near.empty());
  EXPECT_EQ(near[0], "test.good");
  EXPECT_TRUE(registry.nearest("completely.different.and.long").empty());
}

// This host's ABI version as the loader's messages write it ("1.1").
const std::string kHostAbi = std::to_string(BECKON_ABI_MAJOR) + "." + std::to_string(BECKON_ABI_MINOR);

TEST(Loader, AbiMajorDiffers) {
  const std::string e = load_error(plugin_file("abi_major"));
  EXPECT_TRUE(contains(e, plugin_file("abi_major").string())) << e;
  EXPECT_TRUE(contains(e, "major")) << e;
  EXPECT_TRUE(contains(e, "2.0")) << e;
  EXPECT_TRUE(contains(e, "host ABI " + kHostAbi)) << e;
}

TEST(Loader, AbiMinorNewer) {
  const std::string e = load_error(plugin_file("abi_minor"));
  EXPECT_TRUE(contains(e, plugin_file("abi_minor").string())) << e;
  EXPECT_TRUE(contains(e, "minor")) << e;
  EXPECT_TRUE(contains(e, "1.9")) << e;
  EXPECT_TRUE(contains(e, "host ABI " + kHostAbi)) << e;
}

// A plugin built against an older minor version of the ABI still loads (minor 0: before
// beckon_host_api.qos_for_topic).
TEST(Loader, AnOlderAbiMinorLoads) {
  const auto lib = host::Library::open(plugin_file("abi_minor0"));
  EXPECT_EQ(lib->descriptor().abi_minor, 0u);
  ASSERT_EQ(lib->descriptor().n_types, 1u);
  EXPECT_STREQ(lib->descriptor().types[0].name, "test.abi_minor0");
}

TEST(Loader, BadMagic) {
  const std::string e = load_error(plugin_file("bad_magic"));
  EXPECT_TRUE(contains(e, plugin_file("bad_magic").string())) << e;
  EXPECT_TRUE(contains(e, "magic")) << e;
}

TEST(Loader, MissingEntrySymbol) {
  const std::string e = load_error(plugin_file("no_entry"));
  EXPECT_TRUE(contains(e, plugin_file("no_entry").string())) << e;
  EXPECT_TRUE(contains(e, "beckon_plugin_library")) << e;
}

TEST(Loader, NotASharedLibrary) {
  TempDir dir;
  const fs::path fake = dir.write("libfake.so", "this is just text, not an ELF file\n");
  const std::string e = load_error(fake);
  EXPECT_TRUE(contains(e, fake.string())) << e;
  EXPECT_TRUE(contains(e, "cannot load")) << e;
  const std::string missing = load_error(dir.path() / "libmissing.so");
  EXPECT_TRUE(contains(missing, "libmissing.so")) << missing;
}

TEST(Loader, RegistryAddLibraryThrowsForBrokenOnes) {
  host::Registry registry;
  for (const char* stem : {"abi_major", "abi_minor", "bad_magic", "no_entry"})
    EXPECT_THROW(registry.add_library(plugin_file(stem)), LoadError) << stem;
  EXPECT_TRUE(registry.types().empty());
}

TEST(Loader, ScanCollectsProblemsAndKeepsGoing) {
  TempDir dir;
  dir.write("libfake.so", "not a library");
  host::Registry registry;
  registry.scan({plugin_dir(), dir.path(), dir.path() / "does-not-exist"});
  // The good libraries load...
  EXPECT_NE(registry.find("test.good"), nullptr);
  EXPECT_NE(registry.find("test.throwing"), nullptr);
  // ...the broken ones are problems, each naming its file.
  const auto& problems = registry.problems();
  for (const char* stem : {"abi_major", "abi_minor", "bad_magic", "no_entry"}) {
    const std::string file = plugin_file(stem).string();
    EXPECT_TRUE(std::any_of(problems.begin(), problems.end(), [&](const std::string& p) { return contains(p, file); }))
        << stem << " is not among the problems";
  }
  EXPECT_TRUE(std::any_of(problems.begin(), problems.end(), [&](const std::string& p) { return contains(p, "libfake.so"); }));
  EXPECT_EQ(registry.find("test.abi_major"), nullptr);
  // ...and the duplicated type is a conflict, found by neither name.
  EXPECT_EQ(registry.find("test.duplicate"), nullptr);
  EXPECT_FALSE(registry.conflict("test.duplicate").empty());
}

TEST(Loader, DuplicateTypeAcrossLibraries) {
  host::Registry registry;
  registry.add_library(plugin_file("duplicate_a"));
  ASSERT_NE(registry.find("test.duplicate"), nullptr);  // alone it is fine
  registry.add_library(plugin_file("duplicate_b"));
  EXPECT_EQ(registry.find("test.duplicate"), nullptr);
  const std::string c = registry.conflict("test.duplicate");
  EXPECT_TRUE(contains(c, "test.duplicate")) << c;
  EXPECT_TRUE(contains(c, plugin_file("duplicate_a").string())) << c;
  EXPECT_TRUE(contains(c, plugin_file("duplicate_b").string())) << c;

  // A config that uses the type gets that message, at the plugin line.
  TempDir dir;
  const fs::path file = dir.write("dup.yaml",
                                  "beckon: 1\n"
                                  "instances:\n"
                                  "  - name: d\n"
                                  "    plugin: test.duplicate\n");
  try {
    host::load_deployment(file, registry);
    ADD_FAILURE() << "a conflicting type was accepted";
  } catch (const host::ConfigError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u) << e.what();
    const host::Diagnostic& d = e.diagnostics()[0];
    EXPECT_EQ(d.line, 4);
    EXPECT_EQ(d.column, 13);
    EXPECT_EQ(d.message, c);
  }
}

TEST(Loader, LibraryOutlivesTheRegistryWhileInUse) {
  std::shared_ptr<const host::Library> keep;
  const beckon_type_desc* desc = nullptr;
  {
    host::Registry registry;
    registry.add_library(plugin_file("good"));
    const host::PluginType* t = registry.find("test.good");
    ASSERT_NE(t, nullptr);
    keep = t->library;
    desc = t->desc;
  }
  // The registry is gone; the descriptor (static data in the library) is still readable.
  EXPECT_STREQ(desc->name, "test.good");
  EXPECT_EQ(keep->descriptor().types, desc);
}

TEST(Loader, TestPluginsAreNotOnTheDefaultSearchPath) {
  // The test plugins live in their own directory: neither `beckon plugins` nor a deployment
  // finds them unless asked to.
  ::unsetenv("BECKON_PLUGIN_PATH");
  auto dirs = host::Registry::default_search_path();
  dirs.emplace_back(BECKON_BUILD_PLUGIN_DIR);  // where the bundled plugins are built
  for (const fs::path& d : dirs) {
    std::error_code ec;
    EXPECT_FALSE(fs::equivalent(d, plugin_dir(), ec)) << d;
  }
  host::Registry registry;
  registry.scan(dirs);
  for (const auto& [name, type] : registry.types()) EXPECT_NE(name.rfind("test.", 0), 0u) << name << " is on the default path";
  // With BECKON_PLUGIN_PATH they are found.
  ::setenv("BECKON_PLUGIN_PATH", plugin_dir().c_str(), 1);
  const auto with_env = host::Registry::default_search_path();
  ::unsetenv("BECKON_PLUGIN_PATH");
  ASSERT_FALSE(with_env.empty());
  EXPECT_EQ(with_env.front(), plugin_dir());
}

// --- the lazy registry: an index of the search path, cached, loading only what is asked for ---

// A folder of copies of test plugins (so files can be changed without touching the build's).
class LazyRegistry : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* stem : {"good", "throwing", "duplicate_a", "duplicate_b"})
      fs::copy_file(plugin_file(stem), plugins_ / ("libbeckon_testplugin_" + std::string(stem) + ".so"));
  }
  host::Registry lazy() const { return host::Registry({plugins_}, cache_); }
  fs::path copy(const char* stem) const { return fs::weakly_canonical(plugins_ / ("libbeckon_testplugin_" + std::string(stem) + ".so")); }

  TempDir dir_;
  const fs::path plugins_ = [this] {
    fs::create_directories(dir_.path() / "plugins");
    return dir_.path() / "plugins";
  }();
  const fs::path cache_ = dir_.path() / "cache" / "registry.json";
};

TEST_F(LazyRegistry, FindLoadsOnlyTheLibraryOfTheType) {
  const host::Registry registry = lazy();
  EXPECT_TRUE(registry.loaded_files().empty());  // nothing before a type is asked for
  const host::PluginType* t = registry.find("test.throwing");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->library->path(), copy("throwing"));
  EXPECT_EQ(registry.loaded_files(), std::vector<fs::path>{copy("throwing")});
  // Its other types come with it; another library's types load it too.
  EXPECT_NE(registry.find("test.good"), nullptr);
  EXPECT_EQ(registry.loaded_files().size(), 2u);
  EXPECT_EQ(registry.find("test.nothing"), nullptr);
  EXPECT_TRUE(fs::exists(cache_)) << "the index was not cached";
}

TEST_F(LazyRegistry, ConflictsAndSuggestionsComeFromTheIndex) {
  const host::Registry registry = lazy();
  EXPECT_EQ(registry.find("test.duplicate"), nullptr);
  const std::string c = registry.conflict("test.duplicate");
  EXPECT_TRUE(contains(c, copy("duplicate_a").string()) && contains(c, copy("duplicate_b").string())) << c;
  EXPECT_TRUE(registry.loaded_files().empty()) << "a conflict is known without loading either library";
  const auto near = registry.nearest("test.thrwing");
  ASSERT_FALSE(near.empty());
  EXPECT_EQ(near[0], "test.throwing");
  EXPECT_TRUE(registry.loaded_files().empty());
}

TEST_F(LazyRegistry, ACachedLibraryIsNotOpenedAgainUntilItChanges) {
  lazy().find("test.good");  // builds the cache
  ASSERT_TRUE(fs::exists(cache_));
  // Garbage in place of the duplicate library, with the size and mtime the cache knows: a lazy
  // registry that trusts its cache never opens it, so it reports no problem.
  const fs::path file = copy("duplicate_a");
  const auto size = fs::file_size(file);
  struct stat before {};
  ASSERT_EQ(::stat(file.c_str(), &before), 0);
  fs::resize_file(file, 0);
  { std::ofstream(file, std::ios::binary) << std::string(size, 'x'); }
  const timespec times[2] = {before.st_atim, before.st_mtim};
  ASSERT_EQ(::utimensat(AT_FDCWD, file.c_str(), times, 0), 0);
  const host::Registry trusting = lazy();
  EXPECT_NE(trusting.find("test.good"), nullptr);
  EXPECT_TRUE(trusting.problems().empty()) << trusting.problems().front();
  // Once its mtime changes it is indexed again, and found broken.
  const timespec later[2] = {before.st_atim, {before.st_mtim.tv_sec + 10, 0}};
  ASSERT_EQ(::utimensat(AT_FDCWD, file.c_str(), later, 0), 0);
  const host::Registry fresh = lazy();
  EXPECT_NE(fresh.find("test.good"), nullptr);
  ASSERT_EQ(fresh.problems().size(), 1u);
  EXPECT_TRUE(contains(fresh.problems()[0], file.string())) << fresh.problems()[0];
  // The duplicate is gone with it: test.duplicate has one library now.
  EXPECT_NE(fresh.find("test.duplicate"), nullptr);
}

TEST_F(LazyRegistry, AnUnreadableOrForeignCacheIsRebuilt) {
  fs::create_directories(cache_.parent_path());
  std::ofstream(cache_) << "{ not json";
  EXPECT_NE(lazy().find("test.good"), nullptr);
  std::ofstream(cache_) << R"({"host":"beckon 0.0.1, ABI 0.9","libraries":[{"file":"x","mtime_ns":1,"size":2,"types":["test.good"],"error":""}]})";
  EXPECT_NE(lazy().find("test.good"), nullptr);
  // Without a cache file at all (BECKON_REGISTRY set empty) it still works, indexing each time.
  EXPECT_NE(host::Registry({plugins_}, {}).find("test.good"), nullptr);
}

class LoaderRuntime : public ::testing::Test {
 protected:
  void SetUp() override { load_plugins(registry_, {"good", "throwing"}); }
  host::Deployment deployment(const std::string& instances_yaml, const std::string& clock = "replay") {
    const fs::path file = dir_.write("d.yaml", "beckon: 1\ndomain: " + std::to_string(BECKON_TEST_DOMAIN) +
                                                   "\nclock: " + clock + "\ninstances:\n" + instances_yaml);
    return host::load_deployment(file, registry_);
  }
  static host::Runtime::Options quiet() {
    host::Runtime::Options o;
    o.log_level = BECKON_LOG_ERROR;
    return o;
  }
  host::Registry registry_;
  TempDir dir_;
};

TEST_F(LoaderRuntime, ConstructorThrows) {
  for (const char* clock : {"replay", "realtime"}) {
    SCOPED_TRACE(clock);
    host::Runtime runtime(deployment("  - name: first\n"
                                     "    plugin: test.good\n"
                                     "    params: {label: x}\n"
                                     "  - name: broken\n"
                                     "    plugin: test.ctor_throws\n",
                                     clock),
                          quiet());
    EXPECT_FALSE(runtime.start());
    const auto status = runtime.status();
    ASSERT_EQ(status.size(), 2u);
    EXPECT_EQ(status[1].name, "broken");
    EXPECT_EQ(status[1].plugin, "test.ctor_throws");
    EXPECT_NE(status[1].state, host::State::active);
    EXPECT_TRUE(contains(status[1].error, "ctor boom: no such device")) << status[1].error;
    EXPECT_EQ(status[0].state, host::State::inactive);  // configured, never activated
    EXPECT_EQ(status[0].error, "");
    runtime.stop();
    EXPECT_EQ(runtime.status()[0].state, host::State::finalized);
    EXPECT_EQ(runtime.status()[1].state, host::State::finalized);
    // The good instance was taken down properly.
    EXPECT_EQ(plugin_stat("good", "first", "cleanup"), 1);
    EXPECT_EQ(plugin_stat("good", "first", "shutdown"), 1);
  }
}

TEST_F(LoaderRuntime, ConfigureThrows) {
  host::Runtime runtime(deployment("  - name: cfg\n"
                                   "    plugin: test.configure_throws\n"),
                        quiet());
  EXPECT_FALSE(runtime.start());
  const auto s = runtime.status().at(0);
  EXPECT_TRUE(contains(s.error, "configure boom: bad calibration")) << s.error;
  EXPECT_EQ(s.state, host::State::unconfigured);  // error processing recovered
  EXPECT_EQ(plugin_stat("throwing", "cfg", "error_processing"), 1);
}

}  // namespace
}  // namespace beckon::test
