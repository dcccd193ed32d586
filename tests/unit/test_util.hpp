// Helpers shared by the unit tests: temp dirs, the test plugins, polling waits, DDS endpoints.
#pragma once

#include <dlfcn.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "beckon/files/files.hpp"
#include "beckon/host/config.hpp"
#include "beckon/host/registry.hpp"
#include "beckon/msgs.hpp"

#ifndef BECKON_TEST_PLUGIN_DIR
#error "BECKON_TEST_PLUGIN_DIR must be defined"
#endif
#ifndef BECKON_TEST_DOMAIN
#define BECKON_TEST_DOMAIN 150
#endif

namespace beckon::test {
namespace fs = std::filesystem;

inline fs::path plugin_dir() { return fs::path(BECKON_TEST_PLUGIN_DIR); }
// "good" -> <test-plugins>/libbeckon_testplugin_good.so
inline fs::path plugin_file(const std::string& stem) {
  return plugin_dir() / ("libbeckon_testplugin_" + stem + ".so");
}

// A fresh directory under the system temp dir, removed with everything in it.
class TempDir : public files::TempDir {
 public:
  TempDir() : files::TempDir("beckon-unit") {}
};

// Polls pred until it holds or the timeout passes; returns its last value. Generous timeouts
// are fine: a passing test returns as soon as pred holds.
inline bool wait_until(const std::function<bool()>& pred,
                       std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return pred();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

// A counter a test plugin keeps (see tests/plugins/test_stats.hpp); -1 when the instance never
// existed. The library must already be loaded (by a Registry).
inline long long plugin_stat(const std::string& stem, const std::string& instance, const std::string& key) {
  void* handle = dlopen(plugin_file(stem).c_str(), RTLD_NOW | RTLD_NOLOAD);
  if (!handle) {
    ADD_FAILURE() << "plugin library " << stem << " is not loaded";
    return -2;
  }
  using Fn = long long (*)(const char*, const char*);
  auto fn = reinterpret_cast<Fn>(dlsym(handle, "beckon_test_stat"));
  const long long v = fn ? fn(instance.c_str(), key.c_str()) : -3;
  dlclose(handle);
  return v;
}

// A process-unique DDS topic name, so parallel test processes never hear each other.
inline std::string unique_topic(const std::string& base) {
  return "unit/" + std::to_string(getpid()) + "/" + base;
}

// Loads the given test plugins into a registry (failing the test when one does not load).
inline void load_plugins(host::Registry& registry, std::initializer_list<const char*> stems) {
  for (const char* stem : stems) {
    try {
      registry.add_library(plugin_file(stem));
    } catch (const std::exception& e) {
      ADD_FAILURE() << "cannot load test plugin " << stem << ": " << e.what();
    }
  }
}

// --- DDS endpoints for the tests -------------------------------------------------------------

class DdsEntity {
 public:
  DdsEntity() = default;
  explicit DdsEntity(dds_entity_t e) : e_(e) {}
  ~DdsEntity() {
    if (e_ > 0) dds_delete(e_);
  }
  DdsEntity(DdsEntity&& o) noexcept : e_(std::exchange(o.e_, 0)) {}
  DdsEntity& operator=(DdsEntity&& o) noexcept {
    if (this != &o) {
      if (e_ > 0) dds_delete(e_);
      e_ = std::exchange(o.e_, 0);
    }
    return *this;
  }
  dds_entity_t get() const { return e_; }

 private:
  dds_entity_t e_ = 0;
};

// A writer of T on a topic of the runtime's participant (or any participant), with the QoS of
// the given class. Waits until it matches at least `readers` readers.
template <class T>
class TestWriter {
 public:
  TestWriter(dds_entity_t participant, const std::string& topic, dds_qos_t* qos) {
    topic_ = DdsEntity(dds_create_topic(participant, MsgTraits<T>::descriptor(), topic.c_str(), nullptr, nullptr));
    writer_ = DdsEntity(dds_create_writer(participant, topic_.get(), qos, nullptr));
  }
  bool ok() const { return topic_.get() > 0 && writer_.get() > 0; }
  bool wait_for_readers(std::uint32_t readers = 1) const {
    return wait_until([&] {
      dds_publication_matched_status_t st{};
      return dds_get_publication_matched_status(writer_.get(), &st) == DDS_RETCODE_OK && st.current_count >= readers;
    });
  }
  bool write(const T& sample) const { return dds_write(writer_.get(), &sample) == DDS_RETCODE_OK; }
  dds_entity_t entity() const { return writer_.get(); }

 private:
  DdsEntity topic_;
  DdsEntity writer_;
};

template <class T>
class TestReader {
 public:
  TestReader(dds_entity_t participant, const std::string& topic, dds_qos_t* qos) {
    topic_ = DdsEntity(dds_create_topic(participant, MsgTraits<T>::descriptor(), topic.c_str(), nullptr, nullptr));
    reader_ = DdsEntity(dds_create_reader(participant, topic_.get(), qos, nullptr));
  }
  bool ok() const { return topic_.get() > 0 && reader_.get() > 0; }
  // Takes everything there is; fn(const T&) for each valid sample.
  template <class F>
  int take(F&& fn) const {
    constexpr std::size_t kBatch = 32;
    void* samples[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    int count = 0;
    while (true) {
      const dds_return_t n = dds_take(reader_.get(), samples, infos, kBatch, kBatch);
      if (n <= 0) break;
      for (dds_return_t i = 0; i < n; ++i)
        if (infos[i].valid_data) {
          fn(*static_cast<const T*>(samples[i]));
          ++count;
        }
      dds_return_loan(reader_.get(), samples, n);
    }
    return count;
  }
  dds_entity_t entity() const { return reader_.get(); }

 private:
  DdsEntity topic_;
  DdsEntity reader_;
};

inline Sample<beckon_msg_Intent> make_intent(const std::string& action, double confidence = 0.9) {
  Sample<beckon_msg_Intent> intent;
  assign(intent->action, action);
  assign(intent->source, "unit-test");
  assign(intent->text, action);
  assign(intent->header.frame_id_, "");
  intent->confidence = confidence;
  return intent;
}

}  // namespace beckon::test
