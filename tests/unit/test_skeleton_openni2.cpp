// skeleton.openni2 in-process. Without NiTE2 (never installed here, and there is no camera): with
// missing_device: error configure fails naming libNiTE2.so; with wait the instance comes up, says
// so once, publishes nothing and goes down cleanly. The tracking path runs against a stand-in for
// NiTE2 and OpenNI2 (tests/unit/fake_nite2.cpp: two people, one of whom
// becomes tracked), which checks the plugin's side of the binding: what it calls in which order,
// that it releases everything, and the joints it publishes. Real NiTE2 stays untested.
#include <dlfcn.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "beckon/host/runtime.hpp"
#include "beckon/skeleton/joints.hpp"
#include "plugin_test.hpp"

#ifndef BECKON_FAKE_NITE2
#error "BECKON_FAKE_NITE2 must name the stand-in library"
#endif

namespace beckon::test {
namespace {

using std::chrono::milliseconds;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::size_t occurrences(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

bool nite2_installed() {
  void* handle = dlopen("libNiTE2.so", RTLD_LAZY | RTLD_LOCAL);
  if (handle) dlclose(handle);
  return handle != nullptr;
}

// The stand-in's controls and counters. Loaded into the global scope before the plugin, for the
// whole process (it is never unloaded): the plugin links libOpenNI2, and symbols of the global
// scope come first, so its oni* calls reach the stand-in.
class Fake {
 public:
  Fake() : handle_(dlopen(BECKON_FAKE_NITE2, RTLD_NOW | RTLD_GLOBAL | RTLD_NODELETE)) {
    if (!handle_) return;
    set_devices_ = reinterpret_cast<void (*)(int)>(dlsym(handle_, "fake_nite2_set_devices"));
    reset_ = reinterpret_cast<void (*)()>(dlsym(handle_, "fake_nite2_reset"));
    stat_ = reinterpret_cast<long long (*)(const char*)>(dlsym(handle_, "fake_nite2_stat"));
  }
  ~Fake() {
    if (handle_) dlclose(handle_);
  }
  Fake(const Fake&) = delete;
  Fake& operator=(const Fake&) = delete;
  bool ok() const { return set_devices_ && reset_ && stat_; }
  void set_devices(int n) const { set_devices_(n); }
  void reset() const { reset_(); }
  long long stat(const char* key) const { return stat_(key); }

  // Everything the plugin started it stopped again, and it never misused the API.
  void expect_all_released() const {
    EXPECT_EQ(stat("bad_calls"), 0);
    EXPECT_EQ(stat("trackers_open"), 0);
    EXPECT_EQ(stat("frames_out"), 0);
    EXPECT_EQ(stat("device_lists_out"), 0);
    EXPECT_EQ(stat("oni_init"), stat("oni_shutdown"));
    EXPECT_EQ(stat("nite_init"), stat("nite_shutdown"));
    EXPECT_EQ(stat("callbacks_registered"), stat("callbacks_unregistered"));
  }

 private:
  void* handle_;
  void (*set_devices_)(int) = nullptr;
  void (*reset_)() = nullptr;
  long long (*stat_)(const char*) = nullptr;
};

struct Seen {
  std::string body_id;
  std::uint64_t frame_index;
  std::string frame_id;
  std::string source;
  std::vector<std::string> names;
  std::map<std::string, skeleton::JointValue> joints;
};

class SkeletonOpenNi2 : public PluginTest {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fake_.ok()) << BECKON_FAKE_NITE2 << ": " << dlerror();
    fake_.reset();
    load_bundled("skeleton_openni2");
  }
  void TearDown() override {
    if (rt_) rt_->stop();
  }

  // Parameters that make the plugin load the stand-in for NiTE2 (it stands in for OpenNI2 too:
  // Fake loads it globally, so its oni* functions come before libOpenNI2's).
  static std::string faked(const std::string& more = {}) {
    return "{nite_library: '" + std::string(BECKON_FAKE_NITE2) + "'" + (more.empty() ? "" : ", " + more) + "}";
  }

  // A realtime deployment of one skeleton.openni2; its Skeletons reach reader_ without loss.
  void make(const std::string& params_yaml) {
    rt_ = runtime(instance(instance_, "skeleton.openni2", params_yaml, {{"skeleton", topic_}}), "realtime",
                  lossless({topic_}));
    reader_ = lossless_reader<beckon_msg_Skeleton>(*rt_, topic_, BECKON_QOS_SENSOR);
  }

  void drain() {
    reader_->take([&](const beckon_msg_Skeleton& s) {
      Seen seen{std::string(str(s.body_id)), s.frame_index, std::string(str(s.header.frame_id_)),
                std::string(str(s.source)), {}, {}};
      for (std::uint32_t i = 0; i < s.joints._length; ++i) {
        const std::string name(str(s.joints._buffer[i].name));
        seen.names.push_back(name);
        seen.joints[name] = skeleton::joint(s, name);
      }
      seen_.push_back(std::move(seen));
    });
  }
  bool wait_for(std::size_t n) {
    return wait_until([&] {
      drain();
      return seen_.size() >= n;
    });
  }

  // The configure error of a deployment that must not start.
  std::string start_error(const std::string& params_yaml) {
    make(params_yaml);
    const std::string error = PluginTest::start_error(*rt_);
    rt_.reset();
    return error;
  }

  host::InstanceStatus status() const { return rt_->status().front(); }

  Fake fake_;
  const std::string instance_ = "kinect_" + std::to_string(getpid());
  const std::string topic_ = unique_topic("skeleton");
  std::unique_ptr<host::Runtime> rt_;
  std::unique_ptr<TestReader<beckon_msg_Skeleton>> reader_;
  std::vector<Seen> seen_;
};

TEST_F(SkeletonOpenNi2, WithoutNiTE2ErrorModeFailsConfigureNamingTheLibrary) {
  if (nite2_installed()) GTEST_SKIP() << "libNiTE2.so is installed here";
  const std::string error = start_error("{missing_device: error}");
  EXPECT_TRUE(contains(error, "configure failed")) << error;
  EXPECT_TRUE(contains(error, "skeleton.openni2: libNiTE2.so not found (NiTE2 ")) << error;
  EXPECT_TRUE(contains(error, "nite_library")) << error;  // says how to point at it
}

TEST_F(SkeletonOpenNi2, WithoutNiTE2WaitModeRunsLogsOncePublishesNothing) {
  if (nite2_installed()) GTEST_SKIP() << "libNiTE2.so is installed here";
  CaptureStderr err;
  make("{retry: 0.1}");
  ASSERT_TRUE(rt_->start()) << status().error;
  std::this_thread::sleep_for(milliseconds(800));  // about 7 retries
  drain();
  EXPECT_TRUE(seen_.empty());
  EXPECT_EQ(status().state, host::State::active);
  EXPECT_TRUE(status().error.empty()) << status().error;
  ASSERT_EQ(rt_->transition(instance_, host::Transition::deactivate), host::Outcome::success);
  ASSERT_EQ(rt_->transition(instance_, host::Transition::cleanup), host::Outcome::success);
  EXPECT_EQ(status().state, host::State::unconfigured);
  rt_->stop();
  const std::string log = err.text();
  EXPECT_EQ(occurrences(log, "libNiTE2.so not found"), 1u) << log;
  EXPECT_TRUE(contains(log, "retrying every 0.1 s (missing_device: wait)")) << log;
}

// Deactivate does not wait for the next attempt: with 10 s between attempts it returns in a small
// fraction of that (a ratio, not a wall-clock bound, so a loaded machine does not fail it).
TEST_F(SkeletonOpenNi2, DeactivateDoesNotWaitForTheNextRetry) {
  fake_.set_devices(0);
  CaptureStderr err;
  make(faked("retry: 10"));
  ASSERT_TRUE(rt_->start()) << status().error;
  ASSERT_TRUE(wait_until([&] { return fake_.stat("oni_init") >= 1; }));  // now asleep until the next
  const auto before = std::chrono::steady_clock::now();
  ASSERT_EQ(rt_->transition(instance_, host::Transition::deactivate), host::Outcome::success);
  const std::chrono::duration<double> took = std::chrono::steady_clock::now() - before;
  EXPECT_LT(took.count() / 10.0, 0.1) << took.count() << " s to deactivate";
  EXPECT_EQ(fake_.stat("oni_init"), 1);  // and did not try again on the way out
  rt_->stop();
}

TEST_F(SkeletonOpenNi2, NoDeviceInErrorModeFailsConfigureAndReleasesOpenNI2) {
  fake_.set_devices(0);
  const std::string error = start_error(faked("missing_device: error"));
  EXPECT_TRUE(contains(error, "skeleton.openni2: no OpenNI2 device (plug in the camera")) << error;
  EXPECT_GE(fake_.stat("oni_init"), 1);
  EXPECT_EQ(fake_.stat("nite_init"), 0);  // NiTE2 is not started without a device
  fake_.expect_all_released();
}

TEST_F(SkeletonOpenNi2, TracksNewUsersAndPublishesTrackedOnesInTheSensorFrame) {
  make(faked());
  ASSERT_TRUE(rt_->start()) << status().error;
  ASSERT_TRUE(wait_for(10)) << seen_.size() << " skeletons";
  // Both users were asked for, once; only user 3 ever gets tracked.
  EXPECT_EQ(fake_.stat("start_tracking_3"), 1);
  EXPECT_EQ(fake_.stat("start_tracking_5"), 1);
  const std::vector<std::string> names = {"head",      "neck",        "left_shoulder", "right_shoulder", "left_elbow",
                                          "right_elbow", "left_hand", "right_hand",    "spine",          "left_hip",
                                          "right_hip", "left_knee",   "right_knee",    "left_foot",      "right_foot",
                                          "hip_center"};
  for (std::size_t i = 0; i < seen_.size(); ++i) {
    const Seen& s = seen_[i];
    EXPECT_EQ(s.body_id, "nite3");
    EXPECT_EQ(s.frame_index, i);
    EXPECT_EQ(s.frame_id, "openni2_depth");
    EXPECT_EQ(s.source, instance_);
    EXPECT_EQ(s.names, names);
  }
  // Joint j of the stand-in is at NiTE (100 + 10 j, 1000 - 50 j, 2000 + 20 j) mm: x right, y up,
  // z away. In the sensor frame: x ahead = z, y left = -x, z up = y, metres.
  const Seen& s = seen_.front();
  for (int j = 0; j < 15; ++j) {
    const skeleton::JointValue& v = s.joints.at(names[static_cast<std::size_t>(j)]);
    EXPECT_NEAR(v.x, (2000 + 20 * j) / 1000.0, 1e-6) << names[static_cast<std::size_t>(j)];
    EXPECT_NEAR(v.y, -(100 + 10 * j) / 1000.0, 1e-6) << names[static_cast<std::size_t>(j)];
    EXPECT_NEAR(v.z, (1000 - 50 * j) / 1000.0, 1e-6) << names[static_cast<std::size_t>(j)];
    EXPECT_DOUBLE_EQ(v.confidence, j % 2 ? 0.5 : 1.0) << names[static_cast<std::size_t>(j)];
  }
  const skeleton::JointValue& hips = s.joints.at("hip_center");  // between left (9) and right (10)
  EXPECT_NEAR(hips.x, (2180 + 2200) / 2000.0, 1e-6);
  EXPECT_NEAR(hips.y, -(190 + 200) / 2000.0, 1e-6);
  EXPECT_NEAR(hips.z, (550 + 500) / 2000.0, 1e-6);
  EXPECT_DOUBLE_EQ(hips.confidence, 0.5);  // the smaller of the two

  // Deactivated, nothing more; activated again, frame_index counts on.
  ASSERT_EQ(rt_->transition(instance_, host::Transition::deactivate), host::Outcome::success);
  std::this_thread::sleep_for(milliseconds(100));
  drain();
  const std::size_t at_stop = seen_.size();
  std::this_thread::sleep_for(milliseconds(200));
  drain();
  EXPECT_EQ(seen_.size(), at_stop);
  ASSERT_EQ(rt_->transition(instance_, host::Transition::activate), host::Outcome::success);
  ASSERT_TRUE(wait_for(at_stop + 3));
  for (std::size_t i = 0; i < seen_.size(); ++i) EXPECT_EQ(seen_[i].frame_index, i);
  EXPECT_EQ(fake_.stat("trackers_made"), 1);  // the tracker stays up from configure to cleanup

  ASSERT_EQ(rt_->transition(instance_, host::Transition::deactivate), host::Outcome::success);
  ASSERT_EQ(rt_->transition(instance_, host::Transition::cleanup), host::Outcome::success);
  EXPECT_EQ(fake_.stat("nite_shutdown"), 1);
  fake_.expect_all_released();
}

TEST_F(SkeletonOpenNi2, WaitModeStartsOnceTheCameraIsPluggedIn) {
  fake_.set_devices(0);
  CaptureStderr err;
  make(faked("retry: 0.1, body_prefix: body, frame_id: xtion"));
  ASSERT_TRUE(rt_->start()) << status().error;
  std::this_thread::sleep_for(milliseconds(500));
  drain();
  EXPECT_TRUE(seen_.empty());
  EXPECT_GE(fake_.stat("oni_init"), 3);  // retried
  fake_.set_devices(1);
  ASSERT_TRUE(wait_for(3)) << seen_.size() << " skeletons";
  EXPECT_EQ(seen_.front().body_id, "body3");
  EXPECT_EQ(seen_.front().frame_id, "xtion");
  EXPECT_EQ(status().state, host::State::active);
  rt_->stop();
  fake_.expect_all_released();
  const std::string log = err.text();
  EXPECT_EQ(occurrences(log, "no OpenNI2 device"), 1u) << log;
}

TEST_F(SkeletonOpenNi2, MirroredStreamFlipsTheLateralAxis) {
  make(faked("mirrored: true"));
  ASSERT_TRUE(rt_->start()) << status().error;
  ASSERT_TRUE(wait_for(1));
  const skeleton::JointValue head = seen_.front().joints.at("head");
  EXPECT_NEAR(head.x, 2.0, 1e-6);
  EXPECT_NEAR(head.y, 0.1, 1e-6);  // NiTE x = +100 mm points to the sensor's left when mirrored
  EXPECT_NEAR(head.z, 1.0, 1e-6);
  rt_->stop();
  fake_.expect_all_released();
}

}  // namespace
}  // namespace beckon::test
