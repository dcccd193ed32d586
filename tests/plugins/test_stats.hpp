// Counters a test plugin keeps per instance, read by the unit tests through one exported C
// function (the tests dlopen the already loaded library with RTLD_NOLOAD and look it up).
// Each plugin library has its own copy: plugins are built with hidden visibility.
#pragma once

#include <map>
#include <mutex>
#include <string>

#include "beckon/plugin_abi.h"

namespace beckon_test {

class Stats {
 public:
  static Stats& get() {
    static Stats stats;
    return stats;
  }
  void reset(const std::string& instance) {
    std::lock_guard lock(mutex_);
    counters_[instance].clear();
  }
  void add(const std::string& instance, const std::string& key, long long delta = 1) {
    std::lock_guard lock(mutex_);
    counters_[instance][key] += delta;
  }
  void set(const std::string& instance, const std::string& key, long long value) {
    std::lock_guard lock(mutex_);
    counters_[instance][key] = value;
  }
  void raise_to(const std::string& instance, const std::string& key, long long value) {
    std::lock_guard lock(mutex_);
    long long& v = counters_[instance][key];
    if (value > v) v = value;
  }
  long long value(const std::string& instance, const std::string& key) {
    std::lock_guard lock(mutex_);
    auto it = counters_.find(instance);
    if (it == counters_.end()) return -1;  // the instance never existed
    auto k = it->second.find(key);
    return k == it->second.end() ? 0 : k->second;
  }

 private:
  std::mutex mutex_;
  std::map<std::string, std::map<std::string, long long>> counters_;
};

}  // namespace beckon_test

// One definition per library (several translation units may include this header).
#define BECKON_TEST_STATS_EXPORT                                                        \
  extern "C" BECKON_EXPORT long long beckon_test_stat(const char* instance, const char* key) { \
    return ::beckon_test::Stats::get().value(instance, key);                           \
  }
