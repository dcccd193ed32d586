// The scaffolding of the in-process plugin tests: a fixture that loads plugin libraries, writes
// a deployment of them into a temp dir and runs it on the real bus, in this process.
//
//   class MyPlugin : public beckon::test::PluginTest {
//     void SetUp() override { load_bundled("fusion_integrator"); }
//   };
//   TEST_F(MyPlugin, Something) {
//     auto rt = runtime(instance("fusion", "fusion.integrator", "{window: 2}", {{"command", topic}}));
//     ...
//   }
#pragma once

#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>

#include "beckon/host/config.hpp"
#include "beckon/host/registry.hpp"
#include "beckon/host/runtime.hpp"
#include "test_util.hpp"

#ifndef BECKON_BUILD_PLUGIN_DIR
#error "BECKON_BUILD_PLUGIN_DIR must be defined"
#endif

namespace beckon::test {

// std::cerr into a string while it lives: the host logs warnings and errors there (under its log
// mutex, so a plugin's thread may write while this lives; read it once the runtime stopped).
class CaptureStderr {
 public:
  CaptureStderr() : old_(std::cerr.rdbuf(text_.rdbuf())) {}
  ~CaptureStderr() { std::cerr.rdbuf(old_); }
  CaptureStderr(const CaptureStderr&) = delete;
  CaptureStderr& operator=(const CaptureStderr&) = delete;
  std::string text() const { return text_.str(); }

 private:
  std::ostringstream text_;
  std::streambuf* old_;
};

class PluginTest : public ::testing::Test {
 protected:
  // A bundled plugin library by its target name ("fusion_integrator"), from the build tree.
  void load_bundled(const std::string& target) {
    const fs::path file = fs::path(BECKON_BUILD_PLUGIN_DIR) / ("libbeckon_" + target + ".so");
    try {
      registry_.add_library(file);
    } catch (const std::exception& e) {
      FAIL() << "cannot load " << file << ": " << e.what();
    }
  }
  // Test plugins (tests/plugins) by stem: "good" is libbeckon_testplugin_good.so.
  void load_test_plugins(std::initializer_list<const char*> stems) { load_plugins(registry_, stems); }

  // One instance of a deployment: its YAML list item.
  static std::string instance(const std::string& name, const std::string& plugin, const std::string& params = "{}",
                              const std::map<std::string, std::string>& remap = {}) {
    std::string yaml = "  - name: " + name + "\n    plugin: " + plugin + "\n    params: " + params + "\n";
    if (!remap.empty()) {
      yaml += "    remap: {";
      bool first = true;
      for (const auto& [port, topic] : remap) yaml += (first ? "" : ", ") + port + ": " + topic, first = false;
      yaml += "}\n";
    }
    return yaml;
  }

  // Options that keep a test's output to the errors it does not expect.
  static host::Runtime::Options quiet(bool health = false) {
    host::Runtime::Options o;
    o.log_level = BECKON_LOG_ERROR;
    o.publish_health = health;
    return o;
  }

  // A deployment of these instances on this binary's domain, loaded and validated (throws
  // ConfigError). qos_yaml: lines of the config's qos map ("  topic: {depth: 10}\n").
  host::Deployment deployment(const std::string& instances_yaml, const std::string& clock = "replay",
                              const std::string& qos_yaml = {}, double linger = 0) const {
    std::ostringstream yaml;
    yaml << "beckon: 1\ndomain: " << BECKON_TEST_DOMAIN << "\nclock: " << clock << "\nlinger: " << linger << "\n";
    if (!qos_yaml.empty()) yaml << "qos:\n" << qos_yaml;
    yaml << "instances:\n" << instances_yaml;
    return host::load_deployment(dir_.write("d.yaml", yaml.str()), registry_);
  }
  std::unique_ptr<host::Runtime> runtime(const std::string& instances_yaml, const std::string& clock = "replay",
                                         const std::string& qos_yaml = {}, host::Runtime::Options options = quiet()) const {
    return std::make_unique<host::Runtime>(deployment(instances_yaml, clock, qos_yaml), options);
  }

  // Config qos lines making these topics reliable and deep, so a test loses no sample.
  static std::string lossless(std::initializer_list<std::string> topics) {
    std::string yaml;
    for (const std::string& t : topics) yaml += "  " + t + ": {reliability: reliable, depth: 1000}\n";
    return yaml;
  }

  // A reliable keep-all reader on the runtime's participant, with a class's other settings.
  template <class T>
  static std::unique_ptr<TestReader<T>> lossless_reader(host::Runtime& rt, const std::string& topic,
                                                        beckon_qos_class qos_class) {
    const host::QosPtr q = host::make_qos(qos_class);
    dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
    auto reader = std::make_unique<TestReader<T>>(rt.participant(), topic, q.get());
    EXPECT_TRUE(reader->ok()) << topic;
    return reader;
  }

  // Drives the runtime until pred holds (replay: the scheduler steps; realtime: time passes),
  // bounded by wall time.
  static bool spin_until(host::Runtime& rt, const std::function<bool()>& pred) {
    return wait_until([&] {
      rt.spin(0.001);
      return pred();
    });
  }

  // The status of one instance.
  static host::InstanceStatus status_of(const host::Runtime& rt, const std::string& name) {
    for (const auto& s : rt.status())
      if (s.name == name) return s;
    ADD_FAILURE() << "no instance " << name;
    return {};
  }

  // The configure error of a runtime that must not start (it is stopped afterwards).
  static std::string start_error(host::Runtime& rt) {
    EXPECT_FALSE(rt.start()) << "it started";
    const std::string error = rt.status().front().error;
    rt.stop();
    return error;
  }

  host::Registry registry_;
  TempDir dir_;
};

}  // namespace beckon::test
