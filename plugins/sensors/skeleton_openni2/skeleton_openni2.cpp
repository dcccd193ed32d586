// skeleton.openni2: live skeletons from an OpenNI2 depth camera (Kinect v1 through libfreenect's
// OpenNI2 driver, Asus Xtion, PrimeSense Carmine) tracked by NiTE2: one beckon::msg::Skeleton per
// tracked person per depth frame, in the REP 103 sensor frame.
//
// OpenNI2 (Debian: libopenni2-dev) is linked with its own headers. NiTE2, which does the skeleton
// tracking, is proprietary and in no distribution (users install it from their camera's vendor),
// so there are no headers to build against: this file declares the few C functions it calls and
// the structs it reads, and loads libNiTE2.so when an instance is configured. The plugin builds
// everywhere and says at run time what is missing.
//
// The NiTE2 declarations follow NiTE 2.2.0.5's (NiteVersion.h) NiteCAPI.h, NiteCTypes.h and
// NiteCEnums.h, as NiTE 2.2 ships them (public copy: github.com/tomerfiliba/PrimeSense,
// res/include/); facts, not copies. NiTE 2.0 betas differ (no poses[] in NiteUserData, user
// states numbered 0..3 instead of bit flags) and are not supported.
#include <OniCAPI.h>
#include <dlfcn.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <stop_token>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "beckon/plugin.hpp"
#include "beckon/skeleton/joints.hpp"

namespace {

using SteadyClock = std::chrono::steady_clock;

// --- NiTE 2.2 C API (NiteCAPI.h, NiteCTypes.h, NiteCEnums.h) ------------------------------------
namespace nite {

// C enums of these ranges are int on the ABIs NiTE2 ships for (x86, x64, ARM Linux).
using Status = int;               // NiteStatus
constexpr Status kStatusOk = 0;   // NITE_STATUS_OK
using UserId = std::int16_t;      // NiteUserId (short int)
using TrackerHandle = void*;      // NiteUserTrackerHandle: a pointer to NiTE's tracker
constexpr int kJointCount = 15;   // NITE_JOINT_COUNT
constexpr int kPoseCount = 2;     // NITE_POSE_COUNT
// NiteUserState, bit flags in NiteUserData::state.
constexpr int kUserVisible = 1;   // NITE_USER_STATE_VISIBLE
constexpr int kUserNew = 2;       // NITE_USER_STATE_NEW: the first frame with this user
constexpr int kUserLost = 4;      // NITE_USER_STATE_LOST: the last frame with this user
// NiteSkeletonState.
constexpr int kSkeletonNone = 0;     // NITE_SKELETON_NONE: tracking not requested
constexpr int kSkeletonTracked = 2;  // NITE_SKELETON_TRACKED

struct Point3f {
  float x, y, z;
};
struct Quaternion {
  float x, y, z, w;
};
struct SkeletonJoint {
  int jointType;  // NiteJointType
  Point3f position;  // mm, OpenNI world coordinates (see to_sensor_frame)
  float positionConfidence;
  Quaternion orientation;
  float orientationConfidence;
};
struct BoundingBox {
  Point3f min, max;
};
struct PoseData {
  int type;  // NitePoseType
  int state;
};
struct Skeleton {
  SkeletonJoint joints[kJointCount];  // indexed by NiteJointType
  int state;                          // NiteSkeletonState
};
struct UserData {
  UserId id;
  BoundingBox boundingBox;
  Point3f centerOfMass;
  int state;  // NiteUserState flags
  Skeleton skeleton;
  PoseData poses[kPoseCount];
};
struct UserMap {
  UserId* pixels;
  int width, height, stride;
};
struct Plane {
  Point3f point, normal;
};
struct UserTrackerFrame {
  int userCount;
  UserData* pUser;
  UserMap userMap;
  void* pDepthFrame;  // OniFrame*
  unsigned long long timestamp;
  int frameIndex;
  float floorConfidence;
  Plane floor;
};
using GeneralCallback = void (*)(void* cookie);  // OniGeneralCallback (ONI_CALLBACK_TYPE: none on Linux)
struct UserTrackerCallbacks {
  GeneralCallback readyForNextFrame;
};
struct Version {
  int major, minor, maintenance, build;
};

// The layout as the compiler that built NiTE2 sees it; a wrong one would read garbage silently.
static_assert(sizeof(SkeletonJoint) == 40);
static_assert(sizeof(Skeleton) == 604);
static_assert(offsetof(UserData, state) == 40 && offsetof(UserData, skeleton) == 44);
static_assert(sizeof(UserData) == 664);
static_assert(sizeof(void*) != 8 || (offsetof(UserTrackerFrame, pUser) == 8 &&
                                     offsetof(UserTrackerFrame, timestamp) == 48 &&
                                     sizeof(UserTrackerFrame) == 88));

using InitializeFn = Status (*)();
using ShutdownFn = void (*)();
using GetVersionFn = Version (*)();
using InitializeUserTrackerFn = Status (*)(TrackerHandle*);
using ShutdownUserTrackerFn = Status (*)(TrackerHandle);
using StartSkeletonTrackingFn = Status (*)(TrackerHandle, UserId);
using RegisterCallbacksFn = Status (*)(TrackerHandle, UserTrackerCallbacks*, void* cookie);
using UnregisterCallbacksFn = void (*)(TrackerHandle, UserTrackerCallbacks*);
using ReadFrameFn = Status (*)(TrackerHandle, UserTrackerFrame**);
using FrameReleaseFn = Status (*)(TrackerHandle, UserTrackerFrame*);

// beckon's name for each NiteJointType (sdk/idl/beckon.idl: ROS4HRI names, Kinect SDK names for
// joints only a Kinect tracks). NiTE's torso is the Kinect SDK's spine.
constexpr std::array<std::string_view, kJointCount> kJointNames = {
    "head",      "neck",       "left_shoulder", "right_shoulder", "left_elbow",
    "right_elbow", "left_hand", "right_hand",   "spine",          "left_hip",
    "right_hip", "left_knee",  "right_knee",    "left_foot",      "right_foot"};
constexpr int kLeftHip = 9;
constexpr int kRightHip = 10;

}  // namespace nite

const std::string kPrefix = "skeleton.openni2: ";  // every message names the plugin

struct DlClose {
  void operator()(void* handle) const { dlclose(handle); }
};
using DlHandle = std::unique_ptr<void, DlClose>;

// RTLD_NODELETE: NiTE2 and OpenNI2 start threads and load OpenNI2's drivers; unmapping their
// code when our handle goes (after a retry or at cleanup) must never pull it from under anything
// they left behind. Loading them again is then cheap.
constexpr int kDlFlags = RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE;

std::string dl_error() {
  const char* why = dlerror();
  return why ? why : "unknown error";
}

template <class Fn>
Fn resolve(void* handle, const std::string& library, const char* symbol) {
  dlerror();
  void* address = dlsym(handle, symbol);
  if (!address)
    throw std::runtime_error(kPrefix + library + " has no " + symbol + " (" + dl_error() +
                             "): not NiTE 2.2 / OpenNI 2.2?");
  return reinterpret_cast<Fn>(address);
}

// libNiTE2.so, loaded, with the functions this plugin calls. Immutable once made.
struct NiteApi {
  explicit NiteApi(const std::string& library) : name(library) {
    void* h = dlopen(library.c_str(), kDlFlags);
    if (!h) {
      const std::string why = dl_error();
      // dlerror names the file it could not open: the library itself, or one it needs.
      if (why.rfind(library + ":", 0) == 0)
        throw std::runtime_error(
            kPrefix + library +
            " not found (NiTE2 does the skeleton tracking; it is proprietary and in no Linux "
            "distribution: install NiTE 2.2 from your camera's vendor and put the folder holding "
            "libNiTE2.so on LD_LIBRARY_PATH, or give its full path in nite_library; " +
            why + ")");
      throw std::runtime_error(kPrefix + library + " was found but cannot be loaded: " + why +
                               " (NiTE2 needs OpenNI2's libOpenNI2.so: install libopenni2-0 and "
                               "libopenni2-dev, or put the vendor's libOpenNI2.so beside it)");
    }
    handle.reset(h);
    initialize = resolve<nite::InitializeFn>(h, name, "niteInitialize");
    shutdown = resolve<nite::ShutdownFn>(h, name, "niteShutdown");
    version = resolve<nite::GetVersionFn>(h, name, "niteGetVersion");
    init_tracker = resolve<nite::InitializeUserTrackerFn>(h, name, "niteInitializeUserTracker");
    shutdown_tracker = resolve<nite::ShutdownUserTrackerFn>(h, name, "niteShutdownUserTracker");
    start_skeleton = resolve<nite::StartSkeletonTrackingFn>(h, name, "niteStartSkeletonTracking");
    register_callbacks = resolve<nite::RegisterCallbacksFn>(h, name, "niteRegisterUserTrackerCallbacks");
    unregister_callbacks =
        resolve<nite::UnregisterCallbacksFn>(h, name, "niteUnregisterUserTrackerCallbacks");
    read_frame = resolve<nite::ReadFrameFn>(h, name, "niteReadUserTrackerFrame");
    release_frame = resolve<nite::FrameReleaseFn>(h, name, "niteUserTrackerFrameRelease");
  }

  std::string name;
  DlHandle handle;
  nite::InitializeFn initialize = nullptr;
  nite::ShutdownFn shutdown = nullptr;
  nite::GetVersionFn version = nullptr;
  nite::InitializeUserTrackerFn init_tracker = nullptr;
  nite::ShutdownUserTrackerFn shutdown_tracker = nullptr;
  nite::StartSkeletonTrackingFn start_skeleton = nullptr;
  nite::RegisterCallbacksFn register_callbacks = nullptr;
  nite::UnregisterCallbacksFn unregister_callbacks = nullptr;
  nite::ReadFrameFn read_frame = nullptr;
  nite::FrameReleaseFn release_frame = nullptr;
};

std::string openni_error() {
  const char* text = oniGetExtendedError();
  return text && *text ? text : "no details";
}

// Runs a function when it goes: the shutdown half of an init/shutdown pair of a C API.
class AtExit {
 public:
  AtExit() = default;
  explicit AtExit(std::function<void()> fn) : fn_(std::move(fn)) {}
  ~AtExit() {
    if (fn_) fn_();
  }
  AtExit(const AtExit&) = delete;
  AtExit& operator=(const AtExit&) = delete;
  AtExit& operator=(AtExit&& other) noexcept {
    if (this != &other) {
      if (fn_) fn_();
      fn_ = std::exchange(other.fn_, nullptr);
    }
    return *this;
  }

 private:
  std::function<void()> fn_;
};

// One joint in the REP 103 sensor frame.
beckon::skeleton::JointValue to_sensor_frame(const nite::SkeletonJoint& j, bool mirrored) {
  // OpenNI world coordinates (OpenNI2 Source/Core/OniStream.cpp, convertDepthToWorldCoordinates):
  // x grows with the depth image's column, y up (0.5 - row / height), z the depth away from the
  // sensor, in mm. Unmirrored, the image is what the sensor sees, so x points to the sensor's
  // right; a mirrored depth stream flips it. REP 103: x ahead, y left, z up, metres.
  constexpr double kMm = 1e-3;
  const double lateral = static_cast<double>(j.position.x) * kMm;
  return {static_cast<double>(j.position.z) * kMm, mirrored ? lateral : -lateral,
          static_cast<double>(j.position.y) * kMm, static_cast<double>(j.positionConfidence)};
}

struct Settings {
  std::string nite_library;
  bool mirrored = false;
};

// NiTE2's user tracker on the default OpenNI2 device, from the libraries to the frame signal.
// Members are made in order and undone in reverse (a failed constructor undoes what it did).
class Tracker {
 public:
  explicit Tracker(const Settings& settings)
      : nite_(std::make_shared<const NiteApi>(settings.nite_library)) {
    // Our own reference on OpenNI2 for the device check, held until NiTE2 is shut down: NiTE2
    // initialises the same OpenNI2 for itself, and an early oniShutdown must not pull it away.
    if (const OniStatus rc = oniInitialize(ONI_API_VERSION); rc != ONI_STATUS_OK)
      throw std::runtime_error(kPrefix + "OpenNI2 did not initialise (status " + std::to_string(rc) + ": " +
                               openni_error() + ")");
    oni_shutdown_ = AtExit([] { oniShutdown(); });
    device_ = first_device();

    if (const nite::Status rc = nite_->initialize(); rc != nite::kStatusOk)
      throw std::runtime_error(kPrefix + "niteInitialize failed (status " + std::to_string(rc) + ")");
    nite_shutdown_ = AtExit([api = nite_] { api->shutdown(); });

    nite::TrackerHandle raw = nullptr;
    if (const nite::Status rc = nite_->init_tracker(&raw); rc != nite::kStatusOk || !raw)
      throw std::runtime_error(
          kPrefix + "NiTE2 could not start its user tracker on " + device_ + " (status " +
          std::to_string(rc) +
          "): another program may be using the camera, or NiTE2 cannot find its data: it reads "
          "NiTE.ini and the NiTE2/ folder from the working directory, so start beckon in the "
          "folder of libNiTE2.so or copy them there");
    handle_ = raw;
    tracker_shutdown_ = AtExit([api = nite_, raw] { api->shutdown_tracker(raw); });

    callbacks_.readyForNextFrame = &Tracker::on_frame_ready;
    if (const nite::Status rc = nite_->register_callbacks(handle_, &callbacks_, this); rc != nite::kStatusOk)
      throw std::runtime_error(kPrefix + "niteRegisterUserTrackerCallbacks failed (status " +
                               std::to_string(rc) + ")");
    unregister_ = AtExit([api = nite_, raw, cb = &callbacks_] { api->unregister_callbacks(raw, cb); });
  }

  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;

  const std::string& device() const { return device_; }
  std::string version() const {
    const nite::Version v = nite_->version();
    return std::to_string(v.major) + "." + std::to_string(v.minor) + "." + std::to_string(v.maintenance) +
           "." + std::to_string(v.build);
  }

  struct FrameRelease {
    std::shared_ptr<const NiteApi> api;
    nite::TrackerHandle tracker;
    void operator()(nite::UserTrackerFrame* frame) const { api->release_frame(tracker, frame); }
  };
  using Frame = std::unique_ptr<nite::UserTrackerFrame, FrameRelease>;

  // The next frame, once NiTE2 says it is ready; nullptr after `timeout` without one or when stop
  // is requested. Throws when NiTE2 cannot read it (the device is gone).
  Frame next(const std::stop_token& stop, std::chrono::milliseconds timeout) {
    {
      std::unique_lock lock(mutex_);
      if (!ready_cv_.wait_for(lock, stop, timeout, [this] { return ready_; })) return nullptr;
      ready_ = false;
    }
    nite::UserTrackerFrame* raw = nullptr;
    const nite::Status rc = nite_->read_frame(handle_, &raw);
    Frame frame(raw, FrameRelease{nite_, handle_});
    if (rc != nite::kStatusOk || !raw)
      throw std::runtime_error(kPrefix + "niteReadUserTrackerFrame failed (status " + std::to_string(rc) +
                               "): was " + device_ + " unplugged?");
    return frame;
  }

  // Asks NiTE2 to track the skeleton of a user (calibration then takes it a second or so).
  nite::Status start_skeleton(nite::UserId user) { return nite_->start_skeleton(handle_, user); }

 private:
  // NiTE2's thread: only wakes the reader.
  static void on_frame_ready(void* cookie) {
    auto* self = static_cast<Tracker*>(cookie);
    {
      std::lock_guard lock(self->mutex_);
      self->ready_ = true;
    }
    self->ready_cv_.notify_one();
  }

  std::string first_device() const {
    OniDeviceInfo* list = nullptr;
    int count = 0;
    if (const OniStatus rc = oniGetDeviceList(&list, &count); rc != ONI_STATUS_OK)
      throw std::runtime_error(kPrefix + "OpenNI2 cannot list devices (status " + std::to_string(rc) + ": " +
                               openni_error() + ")");
    const std::unique_ptr<OniDeviceInfo, std::function<void(OniDeviceInfo*)>> owned(
        list, [](OniDeviceInfo* l) { oniReleaseDeviceList(l); });
    if (count <= 0 || !list)
      throw std::runtime_error(
          kPrefix +
          "no OpenNI2 device (plug in the camera: an Asus Xtion or PrimeSense Carmine needs "
          "libopenni2-0's PS1080 driver, a Kinect v1 libfreenect's OpenNI2 driver "
          "libFreenectDriver.so in OpenNI2's Drivers folder; lsusb should list it, and its udev "
          "rules must let this user open it)");
    const OniDeviceInfo& d = list[0];
    const auto text = [](const char* field) { return std::string(field, strnlen(field, ONI_MAX_STR)); };
    std::string out = "'" + text(d.vendor) + " " + text(d.name) + "' (" + text(d.uri) + ")";
    if (count > 1) out += " (the first of " + std::to_string(count) + " devices)";
    return out;
  }

  std::shared_ptr<const NiteApi> nite_;
  AtExit oni_shutdown_;
  std::string device_;
  AtExit nite_shutdown_;
  nite::TrackerHandle handle_ = nullptr;
  AtExit tracker_shutdown_;
  std::mutex mutex_;
  std::condition_variable_any ready_cv_;
  bool ready_ = false;
  nite::UserTrackerCallbacks callbacks_{};
  AtExit unregister_;  // last: NiTE2 stops calling on_frame_ready before anything it uses goes
};

class SkeletonOpenNi2 : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "skeleton.openni2",
        .kind = beckon::Kind::sensor,
        .version = "1.0.0",
        .description =
            "Live skeletons from an OpenNI2 depth camera (Kinect v1, Asus Xtion, PrimeSense) "
            "tracked by "
            "NiTE2: one Skeleton per tracked person per depth frame, in the sensor frame (REP "
            "103). "
            "Loads libNiTE2.so and libOpenNI2 at run time.",
        .license = "Apache-2.0",
        .params =
            {Param::string("missing_device", "wait",
                           "when NiTE2, OpenNI2 or the camera is missing: wait (log it once, retry "
                           "every 'retry' seconds) or error (configure fails)")
                 .one_of({"wait", "error"}),
             Param::real("retry", 2.0, "seconds between attempts to start tracking while waiting")
                 .range(0.1, 600)
                 .unit("s"),
             Param::string("body_prefix", "nite",
                           "ROS4HRI body id = this + NiTE's user id (nite3)"),
             Param::string("frame_id", "openni2_depth", "header.frame_id: the sensor frame"),
             Param::boolean("mirrored", false,
                            "the depth stream NiTE2 tracks is mirrored, so NiTE's x points to the "
                            "sensor's left (flips the sign of y)"),
             Param::string("nite_library", "libNiTE2.so",
                           "NiTE2's library: a name the loader finds, or a path")},
        .topics = {beckon::writes<beckon_msg_Skeleton>(
            "skeleton", "humans/bodies/skeleton", beckon::Qos::sensor,
            "one frame per tracked body per depth frame (30 Hz)")}};
  }

  void on_configure() override {
    wait_ = param<std::string>("missing_device") == "wait";
    retry_ = beckon::to_nanoseconds(param<double>("retry"));
    body_prefix_ = param<std::string>("body_prefix");
    frame_id_ = param<std::string>("frame_id");
    settings_.mirrored = param<bool>("mirrored");
    settings_.nite_library = param<std::string>("nite_library");
    out_ = publisher<beckon_msg_Skeleton>("skeleton");
    last_error_.clear();
    publish_failed_ = false;
    std::string why;
    if (!open(why)) {
      if (!wait_) throw std::runtime_error(why);
      report(why);
    }
  }

  void on_activate() override {
    active_ = true;
    ++activation_;
    reader_ = std::jthread([this, activation = activation_](std::stop_token stop) { run(stop, activation); });
  }

  void on_deactivate() override { stop_reader(); }
  void on_cleanup() override { release(); }
  void on_shutdown() override { release(); }
  bool on_error() override {
    release();
    return true;
  }

 private:
  // Starts NiTE2's tracker; false with the reason when something is missing.
  bool open(std::string& why) {
    last_attempt_ = SteadyClock::now();
    try {
      tracker_ = std::make_unique<Tracker>(settings_);
    } catch (const std::exception& e) {
      why = e.what();
      return false;
    }
    log_info("tracking skeletons with NiTE ", tracker_->version(), " on ", tracker_->device());
    last_error_.clear();
    users_.clear();
    return true;
  }

  // One clear error per cause: a retry that fails the same way again says nothing.
  void report(const std::string& why) {
    if (why == last_error_) return;
    last_error_ = why;
    log_error(why, "; retrying every ", std::chrono::duration<double>(retry_).count(),
              " s (missing_device: wait)");
  }

  // The reader thread, from activate to deactivate. It alone touches tracker_ and users_ while it
  // runs; DDS writes and host logging are thread-safe. With missing_device: error a failure goes
  // to the executor with post(), so the host runs error processing for this instance.
  void run(const std::stop_token& stop, std::uint64_t activation) {
    std::mutex sleep_mutex;
    std::condition_variable_any sleep_cv;
    while (!stop.stop_requested()) {
      if (!tracker_) {
        {
          std::unique_lock lock(sleep_mutex);
          sleep_cv.wait_until(lock, stop, last_attempt_ + retry_, [] { return false; });
        }
        if (stop.stop_requested()) break;
        std::string why;
        if (!open(why)) report(why);
        continue;
      }
      try {
        // A short wait, so that deactivate is never held up by a camera that went quiet.
        if (const Tracker::Frame frame = tracker_->next(stop, std::chrono::milliseconds(100)))
          handle(*frame);
      } catch (const std::exception& e) {
        const std::string why = e.what();
        tracker_.reset();
        if (!wait_) {
          post([this, activation, why] {
            if (active_ && activation == activation_) throw std::runtime_error(why);
          });
          return;
        }
        report(why);
      }
    }
  }

  // Reader thread: skeleton tracking for users NiTE2 sees, a Skeleton for each tracked one.
  void handle(const nite::UserTrackerFrame& frame) {
    const std::int64_t stamp = now_ns();
    for (int i = 0; i < frame.userCount && frame.pUser; ++i) {
      const nite::UserData& user = frame.pUser[i];
      if (user.state & nite::kUserLost) {
        users_.erase(user.id);
        continue;
      }
      auto [it, first_seen] = users_.try_emplace(user.id);
      // NiTE2 tracks a skeleton only when asked: once per user, when it first shows up (NEW, or
      // already there when this tracker started reading).
      if ((first_seen || (user.state & nite::kUserNew)) && user.skeleton.state == nite::kSkeletonNone)
        if (const nite::Status rc = tracker_->start_skeleton(user.id); rc != nite::kStatusOk)
          log_warn("niteStartSkeletonTracking failed for NiTE user ", user.id, " (status ", rc, ")");
      if (user.skeleton.state != nite::kSkeletonTracked) continue;
      publish(user, stamp, it->second++);
    }
  }

  void publish(const nite::UserData& user, std::int64_t stamp, std::uint64_t frame_index) {
    std::vector<std::string_view> names(nite::kJointNames.begin(), nite::kJointNames.end());
    std::vector<beckon::skeleton::JointValue> values;
    values.reserve(nite::kJointCount + 1);
    for (int j = 0; j < nite::kJointCount; ++j)
      values.push_back(to_sensor_frame(user.skeleton.joints[j], settings_.mirrored));
    // The Kinect SDK's hip centre, which NiTE2 does not track: between the hips.
    const beckon::skeleton::JointValue l = values[nite::kLeftHip];
    const beckon::skeleton::JointValue r = values[nite::kRightHip];
    names.emplace_back("hip_center");
    values.push_back({(l.x + r.x) / 2, (l.y + r.y) / 2, (l.z + r.z) / 2, std::min(l.confidence, r.confidence)});

    beckon::Sample<beckon_msg_Skeleton> msg;
    beckon::set_stamp(msg->header, stamp, frame_id_);
    beckon::assign(msg->body_id, body_prefix_ + std::to_string(user.id));
    beckon::skeleton::assign_joints(*msg, names, values);
    msg->frame_index = frame_index;
    beckon::assign(msg->source, name());
    beckon::assign(msg->clip_id, "");
    beckon::assign(msg->label, "");
    msg->end_of_clip = false;
    if (!out_.publish(*msg) && !publish_failed_) {
      log_warn("could not publish a skeleton (further failures are not logged)");
      publish_failed_ = true;
    }
  }

  void stop_reader() {
    if (reader_.joinable()) {
      reader_.request_stop();
      reader_.join();
    }
    active_ = false;
  }

  void release() {
    stop_reader();
    tracker_.reset();
    users_.clear();
  }

  Settings settings_;
  bool wait_ = true;
  beckon::nanoseconds retry_{beckon::to_nanoseconds(2)};
  std::string body_prefix_, frame_id_;
  beckon::Publisher<beckon_msg_Skeleton> out_;
  std::unique_ptr<Tracker> tracker_;      // configure to cleanup; the reader thread's while it runs
  std::map<nite::UserId, std::uint64_t> users_;  // Skeletons published per user: frame_index
  SteadyClock::time_point last_attempt_{};
  std::string last_error_;                // the cause last logged
  bool publish_failed_ = false;
  bool active_ = false;           // executor thread
  std::uint64_t activation_ = 0;  // executor thread: a failure posted by an older thread is stale
  std::jthread reader_;           // last: stopped and joined before anything it uses is destroyed
};

}  // namespace

BECKON_PLUGIN(SkeletonOpenNi2)
