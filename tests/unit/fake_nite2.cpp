// A stand-in for libNiTE2.so and libOpenNI2 in one library, for tests/unit/test_skeleton_openni2.cpp
// only (never installed). It exports the C functions skeleton.openni2 binds, with the struct
// layouts of NiTE 2.2's NiteCTypes.h / NiteCEnums.h and OpenNI 2.2's OniCTypes.h, declared here
// again on their own, so the plugin's reading of the headers meets a second one. It plays a camera
// that sees two people: user 3, whose skeleton becomes tracked once tracking is asked for, and
// user 5, who stays calibrating. It counts every call and flags misuse (calls out of order,
// frames or lists not released), so a test can check that the plugin cleans up after itself.
//
// What it cannot show: that real NiTE2 behaves like this, or that its ABI is the one declared.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace {

// NiteCTypes.h / NiteCEnums.h (NiTE 2.2.0.5)
struct NitePoint3f {
  float x, y, z;
};
struct NiteQuaternion {
  float x, y, z, w;
};
struct NiteSkeletonJoint {
  int jointType;
  NitePoint3f position;
  float positionConfidence;
  NiteQuaternion orientation;
  float orientationConfidence;
};
struct NiteBoundingBox {
  NitePoint3f min, max;
};
struct NitePoseData {
  int type;
  int state;
};
struct NiteSkeleton {
  NiteSkeletonJoint joints[15];
  int state;
};
struct NiteUserData {
  short id;
  NiteBoundingBox boundingBox;
  NitePoint3f centerOfMass;
  int state;
  NiteSkeleton skeleton;
  NitePoseData poses[2];
};
struct NiteUserMap {
  short* pixels;
  int width, height, stride;
};
struct NitePlane {
  NitePoint3f point, normal;
};
struct NiteUserTrackerFrame {
  int userCount;
  NiteUserData* pUser;
  NiteUserMap userMap;
  void* pDepthFrame;
  unsigned long long timestamp;
  int frameIndex;
  float floorConfidence;
  NitePlane floor;
};
struct NiteUserTrackerCallbacks {
  void (*readyForNextFrame)(void*);
};
struct NiteVersion {
  int major, minor, maintenance, build;
};
enum { kOk = 0, kError = 1 };
enum { kVisible = 1, kNew = 2 };
enum { kSkeletonNone = 0, kSkeletonCalibrating = 1, kSkeletonTracked = 2 };

// OniCTypes.h (OpenNI 2.2)
struct OniDeviceInfo {
  char uri[256];
  char vendor[256];
  char name[256];
  std::uint16_t usbVendorId;
  std::uint16_t usbProductId;
};

// The position of joint j of user 3, in mm (OpenNI world coordinates), and its confidence.
NitePoint3f joint_position(int j) {
  return {100.0f + 10.0f * static_cast<float>(j), 1000.0f - 50.0f * static_cast<float>(j),
          2000.0f + 20.0f * static_cast<float>(j)};
}
float joint_confidence(int j) { return j % 2 ? 0.5f : 1.0f; }

class FakeTracker;

struct Fake {
  std::mutex mutex;
  int devices = 1;
  std::map<std::string, long long> stats;
  int oni_refs = 0;
  bool nite_up = false;
  FakeTracker* tracker = nullptr;
  std::map<OniDeviceInfo*, std::unique_ptr<OniDeviceInfo[]>> device_lists;
};

Fake& fake() {
  static Fake f;
  return f;
}

void bump(const std::string& key, long long by = 1) {
  std::lock_guard lock(fake().mutex);
  fake().stats[key] += by;
}

// A camera at 50 Hz: a thread tells the registered listener of each new frame.
class FakeTracker {
 public:
  FakeTracker() : ticker_([this] { tick(); }) {}
  ~FakeTracker() {
    running_ = false;
    ticker_.join();
  }

  void set_callbacks(NiteUserTrackerCallbacks* cb, void* cookie) {
    std::lock_guard lock(mutex_);
    callbacks_ = cb;
    cookie_ = cookie;
  }
  bool has_callbacks() {
    std::lock_guard lock(mutex_);
    return callbacks_ != nullptr;
  }

  NiteUserTrackerFrame* read() {
    std::lock_guard lock(mutex_);
    auto owned = std::make_unique<Owned>();
    owned->frame.frameIndex = ++frames_;
    owned->frame.timestamp = static_cast<unsigned long long>(frames_) * 20000;
    for (const short id : {short{3}, short{5}}) {
      NiteUserData u{};
      u.id = id;
      int& seen = seen_[id];
      u.state = kVisible | (seen++ == 0 ? kNew : 0);
      const int asked = asked_[id];
      if (asked == 0) {
        u.skeleton.state = kSkeletonNone;
      } else if (id == 3 && asked_frames_[id]++ > 0) {  // a frame of calibration first
        u.skeleton.state = kSkeletonTracked;
        for (int j = 0; j < 15; ++j)
          u.skeleton.joints[j] = {j, joint_position(j), joint_confidence(j), {0, 0, 0, 1}, 0};
      } else {
        u.skeleton.state = kSkeletonCalibrating;
      }
      owned->users.push_back(u);
    }
    owned->frame.userCount = static_cast<int>(owned->users.size());
    owned->frame.pUser = owned->users.data();
    NiteUserTrackerFrame* out = &owned->frame;
    out_[out] = std::move(owned);
    return out;
  }

  bool release(NiteUserTrackerFrame* frame) {
    std::lock_guard lock(mutex_);
    return out_.erase(frame) == 1;
  }
  std::size_t frames_out() {
    std::lock_guard lock(mutex_);
    return out_.size();
  }
  void start_skeleton(short id) {
    std::lock_guard lock(mutex_);
    ++asked_[id];
  }

 private:
  struct Owned {
    NiteUserTrackerFrame frame{};
    std::vector<NiteUserData> users;
  };

  void tick() {
    while (running_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      std::lock_guard lock(mutex_);  // NiTE2 likewise: unregistering waits for a running callback
      if (callbacks_ && callbacks_->readyForNextFrame) callbacks_->readyForNextFrame(cookie_);
    }
  }

  std::mutex mutex_;
  NiteUserTrackerCallbacks* callbacks_ = nullptr;
  void* cookie_ = nullptr;
  int frames_ = 0;
  std::map<short, int> seen_, asked_, asked_frames_;
  std::map<NiteUserTrackerFrame*, std::unique_ptr<Owned>> out_;
  std::atomic<bool> running_{true};
  std::thread ticker_;  // last: started once everything it uses exists
};

}  // namespace

extern "C" {

// --- control, for the test -------------------------------------------------------------------
__attribute__((visibility("default"))) void fake_nite2_set_devices(int n) {
  std::lock_guard lock(fake().mutex);
  fake().devices = n;
}
__attribute__((visibility("default"))) void fake_nite2_reset() {
  std::lock_guard lock(fake().mutex);
  fake().stats.clear();
  fake().devices = 1;
}
__attribute__((visibility("default"))) long long fake_nite2_stat(const char* key) {
  std::lock_guard lock(fake().mutex);
  if (std::strcmp(key, "frames_out") == 0) return fake().tracker ? static_cast<long long>(fake().tracker->frames_out()) : 0;
  if (std::strcmp(key, "trackers_open") == 0) return fake().tracker ? 1 : 0;
  if (std::strcmp(key, "device_lists_out") == 0) return static_cast<long long>(fake().device_lists.size());
  const auto it = fake().stats.find(key);
  return it == fake().stats.end() ? 0 : it->second;
}

// --- OpenNI2 ---------------------------------------------------------------------------------
__attribute__((visibility("default"))) int oniInitialize(int api_version) {
  bump("oni_init");
  if (api_version != 2002) bump("bad_calls");
  std::lock_guard lock(fake().mutex);
  ++fake().oni_refs;
  return kOk;
}
__attribute__((visibility("default"))) void oniShutdown() {
  bump("oni_shutdown");
  std::lock_guard lock(fake().mutex);
  if (fake().oni_refs <= 0 || fake().nite_up) ++fake().stats["bad_calls"];  // NiTE2 still uses it
  --fake().oni_refs;
}
__attribute__((visibility("default"))) int oniGetDeviceList(OniDeviceInfo** devices, int* count) {
  std::lock_guard lock(fake().mutex);
  if (fake().oni_refs <= 0) {
    ++fake().stats["bad_calls"];
    return kError;
  }
  const int n = fake().devices;
  auto list = std::make_unique<OniDeviceInfo[]>(static_cast<std::size_t>(n > 0 ? n : 1));
  for (int i = 0; i < n; ++i) {
    std::snprintf(list[i].uri, sizeof list[i].uri, "fake://%d", i + 1);
    std::snprintf(list[i].vendor, sizeof list[i].vendor, "FakeVendor");
    std::snprintf(list[i].name, sizeof list[i].name, "FakeCam");
  }
  *devices = list.get();
  *count = n;
  fake().device_lists[list.get()] = std::move(list);
  return kOk;
}
__attribute__((visibility("default"))) int oniReleaseDeviceList(OniDeviceInfo* devices) {
  std::lock_guard lock(fake().mutex);
  if (fake().device_lists.erase(devices) != 1) ++fake().stats["bad_calls"];
  return kOk;
}
__attribute__((visibility("default"))) const char* oniGetExtendedError() { return ""; }

// --- NiTE2 -----------------------------------------------------------------------------------
__attribute__((visibility("default"))) int niteInitialize() {
  bump("nite_init");
  std::lock_guard lock(fake().mutex);
  fake().nite_up = true;
  return kOk;
}
__attribute__((visibility("default"))) void niteShutdown() {
  bump("nite_shutdown");
  std::lock_guard lock(fake().mutex);
  if (!fake().nite_up || fake().tracker) ++fake().stats["bad_calls"];
  fake().nite_up = false;
}
__attribute__((visibility("default"))) NiteVersion niteGetVersion() { return {2, 2, 0, 11}; }

__attribute__((visibility("default"))) int niteInitializeUserTracker(void** handle) {
  std::lock_guard lock(fake().mutex);
  if (!fake().nite_up || fake().tracker) {
    ++fake().stats["bad_calls"];
    return kError;
  }
  if (fake().devices <= 0) return kError;
  ++fake().stats["trackers_made"];
  fake().tracker = new FakeTracker;
  *handle = fake().tracker;
  return kOk;
}
__attribute__((visibility("default"))) int niteShutdownUserTracker(void* handle) {
  FakeTracker* tracker = nullptr;
  {
    std::lock_guard lock(fake().mutex);
    if (handle != fake().tracker || !handle) {
      ++fake().stats["bad_calls"];
      return kError;
    }
    tracker = fake().tracker;
    fake().tracker = nullptr;
  }
  if (tracker->has_callbacks() || tracker->frames_out() > 0) bump("bad_calls");
  delete tracker;
  return kOk;
}
__attribute__((visibility("default"))) int niteStartSkeletonTracking(void* handle, short user) {
  bump("start_tracking_" + std::to_string(user));
  static_cast<FakeTracker*>(handle)->start_skeleton(user);
  return kOk;
}
__attribute__((visibility("default"))) int niteRegisterUserTrackerCallbacks(void* handle, NiteUserTrackerCallbacks* cb,
                                                                           void* cookie) {
  bump("callbacks_registered");
  static_cast<FakeTracker*>(handle)->set_callbacks(cb, cookie);
  return kOk;
}
__attribute__((visibility("default"))) void niteUnregisterUserTrackerCallbacks(void* handle, NiteUserTrackerCallbacks*) {
  bump("callbacks_unregistered");
  static_cast<FakeTracker*>(handle)->set_callbacks(nullptr, nullptr);
}
__attribute__((visibility("default"))) int niteReadUserTrackerFrame(void* handle, NiteUserTrackerFrame** frame) {
  bump("frames_read");
  *frame = static_cast<FakeTracker*>(handle)->read();
  return kOk;
}
__attribute__((visibility("default"))) int niteUserTrackerFrameRelease(void* handle, NiteUserTrackerFrame* frame) {
  if (!static_cast<FakeTracker*>(handle)->release(frame)) bump("bad_calls");
  return kOk;
}

}  // extern "C"
