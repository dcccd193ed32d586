// cloud.openni2: the depth of an OpenNI2 camera (Kinect v1 through libfreenect's OpenNI2 driver,
// Asus Xtion, PrimeSense Carmine) as an organised sensor_msgs/PointCloud2, 640 x 480, in the
// sensor frame skeleton.openni2 gives its joints in (REP 103), so a tracked hand lands on its own
// points. OpenNI2's C API (OniCAPI.h, libopenni2-dev) is linked directly.
#include <OniCAPI.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <stop_token>
#include <string>
#include <thread>
#include <utility>

#include "beckon/cloud/pointcloud2.hpp"
#include "beckon/plugin.hpp"
#include "depth_cloud.hpp"

namespace {

using SteadyClock = std::chrono::steady_clock;
using beckon::cloud_openni2::DepthImage;
using beckon::cloud_openni2::Optics;

const std::string kPrefix = "cloud.openni2: ";
constexpr int kWidth = 640, kHeight = 480;

std::string openni_error() {
  const char* e = oniGetExtendedError();
  return e && *e ? e : "no details";
}

std::string text(const char* field) { return std::string(field, strnlen(field, ONI_MAX_STR)); }

const char* no_device_help() {
  return "(plug in the camera: an Asus Xtion or PrimeSense Carmine needs libopenni2-0's PS1080 "
         "driver, a Kinect v1 libfreenect's OpenNI2 driver libFreenectDriver.so in OpenNI2's "
         "Drivers folder; lsusb should list it, and its udev rules must let this user open it)";
}

// One OpenNI2 depth stream at 640 x 480, from initialising OpenNI2 to closing the device; every
// step is undone in reverse order, also when a later one fails.
class Camera {
 public:
  explicit Camera(const std::string& uri) {
    if (const OniStatus rc = oniInitialize(ONI_API_VERSION); rc != ONI_STATUS_OK)
      throw std::runtime_error(kPrefix + "OpenNI2 did not initialise (status " +
                               std::to_string(rc) + ": " + openni_error() + ")");
    initialised_ = true;
    try {
      open(uri);
    } catch (...) {
      close();
      throw;
    }
  }
  ~Camera() { close(); }
  Camera(const Camera&) = delete;
  Camera& operator=(const Camera&) = delete;

  const std::string& device() const { return device_; }
  const Optics& optics() const { return optics_; }
  double metres_per_unit() const { return metres_per_unit_; }
  int fps() const { return fps_; }

  void start() {
    if (started_) return;
    if (const OniStatus rc = oniStreamStart(stream_); rc != ONI_STATUS_OK)
      throw std::runtime_error(kPrefix + "cannot start the depth stream of " + device_ +
                               " (status " + std::to_string(rc) + ": " + openni_error() + ")");
    started_ = true;
  }
  void stop() {
    if (started_) oniStreamStop(stream_);
    started_ = false;
  }

  struct FrameRelease {
    void operator()(OniFrame* f) const { oniFrameRelease(f); }
  };
  using Frame = std::unique_ptr<OniFrame, FrameRelease>;

  // The next depth frame, or nullptr after timeout_ms without one. Throws when the stream fails
  // (the camera is gone).
  Frame next(int timeout_ms) {
    int index = -1;
    OniStreamHandle streams[] = {stream_};
    const OniStatus rc = oniWaitForAnyStream(streams, 1, &index, timeout_ms);
    if (rc == ONI_STATUS_TIME_OUT) return nullptr;
    if (rc != ONI_STATUS_OK)
      throw std::runtime_error(kPrefix + "waiting for depth failed (status " + std::to_string(rc) +
                               ": " + openni_error() + "): was " + device_ + " unplugged?");
    OniFrame* raw = nullptr;
    if (const OniStatus read = oniStreamReadFrame(stream_, &raw); read != ONI_STATUS_OK || !raw)
      throw std::runtime_error(kPrefix + "reading a depth frame failed (status " +
                               std::to_string(read) + ": " + openni_error() + "): was " + device_ +
                               " unplugged?");
    return Frame(raw);
  }

 private:
  void open(const std::string& uri) {
    OniDeviceInfo* list = nullptr;
    int count = 0;
    if (const OniStatus rc = oniGetDeviceList(&list, &count); rc != ONI_STATUS_OK)
      throw std::runtime_error(kPrefix + "OpenNI2 cannot list devices (status " +
                               std::to_string(rc) + ": " + openni_error() + ")");
    std::string chosen;
    for (int i = 0; i < count && list; ++i)
      if (uri.empty() || text(list[i].uri) == uri) {
        chosen =
            "'" + text(list[i].vendor) + " " + text(list[i].name) + "' (" + text(list[i].uri) + ")";
        break;
      }
    if (list) oniReleaseDeviceList(list);
    if (count <= 0) throw std::runtime_error(kPrefix + "no OpenNI2 device " + no_device_help());
    if (chosen.empty())
      throw std::runtime_error(kPrefix + "no OpenNI2 device has uri '" + uri + "' (" +
                               std::to_string(count) +
                               " other device(s) found; leave 'device' empty for any)");
    device_ = chosen;
    if (const OniStatus rc = oniDeviceOpen(uri.empty() ? nullptr : uri.c_str(), &device_handle_);
        rc != ONI_STATUS_OK || !device_handle_)
      throw std::runtime_error(kPrefix + "cannot open " + device_ + " (status " +
                               std::to_string(rc) + ": " + openni_error() +
                               "): another program may be using it");
    const OniSensorInfo* info = oniDeviceGetSensorInfo(device_handle_, ONI_SENSOR_DEPTH);
    if (!info) throw std::runtime_error(kPrefix + device_ + " has no depth sensor");
    // 640 x 480 in millimetres (or tenths of them), the fastest such mode.
    const OniVideoMode* best = nullptr;
    std::string modes;
    for (int i = 0; i < info->numSupportedVideoModes; ++i) {
      const OniVideoMode& m = info->pSupportedVideoModes[i];
      modes += (modes.empty() ? "" : ", ") + std::to_string(m.resolutionX) + "x" +
               std::to_string(m.resolutionY) + "@" + std::to_string(m.fps) + " format " +
               std::to_string(m.pixelFormat);
      const bool depth = m.pixelFormat == ONI_PIXEL_FORMAT_DEPTH_1_MM ||
                         m.pixelFormat == ONI_PIXEL_FORMAT_DEPTH_100_UM;
      if (depth && m.resolutionX == kWidth && m.resolutionY == kHeight &&
          (!best || m.fps > best->fps ||
           (m.fps == best->fps && m.pixelFormat == ONI_PIXEL_FORMAT_DEPTH_1_MM)))
        best = &m;
    }
    if (!best)
      throw std::runtime_error(kPrefix + device_ +
                               " offers no 640x480 depth mode in mm (its modes: " +
                               (modes.empty() ? "none" : modes) + ")");
    const OniVideoMode mode = *best;
    if (const OniStatus rc = oniDeviceCreateStream(device_handle_, ONI_SENSOR_DEPTH, &stream_);
        rc != ONI_STATUS_OK || !stream_)
      throw std::runtime_error(kPrefix + "cannot create the depth stream of " + device_ +
                               " (status " + std::to_string(rc) + ": " + openni_error() + ")");
    if (const OniStatus rc =
            oniStreamSetProperty(stream_, ONI_STREAM_PROPERTY_VIDEO_MODE, &mode, sizeof mode);
        rc != ONI_STATUS_OK)
      throw std::runtime_error(kPrefix + "cannot set 640x480 depth on " + device_ + " (status " +
                               std::to_string(rc) + ": " + openni_error() + ")");
    fps_ = mode.fps;
    metres_per_unit_ = mode.pixelFormat == ONI_PIXEL_FORMAT_DEPTH_100_UM ? 1e-4 : 1e-3;
    float fov = 0;
    int size = sizeof fov;
    if (oniStreamGetProperty(stream_, ONI_STREAM_PROPERTY_HORIZONTAL_FOV, &fov, &size) ==
            ONI_STATUS_OK &&
        fov > 0)
      optics_.horizontal_fov = fov;
    size = sizeof fov;
    if (oniStreamGetProperty(stream_, ONI_STREAM_PROPERTY_VERTICAL_FOV, &fov, &size) ==
            ONI_STATUS_OK &&
        fov > 0)
      optics_.vertical_fov = fov;
    OniBool mirrored = 0;
    size = sizeof mirrored;
    if (oniStreamGetProperty(stream_, ONI_STREAM_PROPERTY_MIRRORING, &mirrored, &size) ==
        ONI_STATUS_OK)
      stream_mirrored_ = mirrored != 0;
  }

  void close() {
    stop();
    if (stream_) oniStreamDestroy(stream_);
    stream_ = nullptr;
    if (device_handle_) oniDeviceClose(device_handle_);
    device_handle_ = nullptr;
    if (initialised_) oniShutdown();
    initialised_ = false;
  }

 public:
  bool stream_mirrored() const { return stream_mirrored_; }

 private:
  bool initialised_ = false;
  OniDeviceHandle device_handle_ = nullptr;
  OniStreamHandle stream_ = nullptr;
  bool started_ = false;
  std::string device_;
  Optics optics_;
  bool stream_mirrored_ = false;
  double metres_per_unit_ = 1e-3;
  int fps_ = 30;
};

class CloudOpenNi2 : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "cloud.openni2",
        .kind = beckon::Kind::sensor,
        .version = "1.0.0",
        .description =
            "Depth from an OpenNI2 camera (Kinect v1, Asus Xtion, PrimeSense) as an organised "
            "640x480 PointCloud2 (x, y, z float32) in skeleton.openni2's sensor frame (REP 103); "
            "NaN where there is no depth.",
        .license = "Apache-2.0",
        .params =
            {Param::string(
                 "device", "",
                 "the OpenNI2 device uri (as `beckon run` logs it); empty = the first one"),
             Param::integer("decimation", 1,
                            "publish every Nth depth frame (1: all, about 30 Hz; 3: about 10 Hz)")
                 .range(1, 300),
             Param::string("frame_id", "openni2_depth",
                           "header.frame_id: the sensor frame (skeleton.openni2's default)"),
             Param::boolean("mirrored", false,
                            "the depth stream is mirrored (OpenNI's x points to the sensor's "
                            "left): flips y, as skeleton.openni2's parameter of that name"),
             Param::string("missing_device", "wait",
                           "when OpenNI2 or the camera is missing: wait (log it once, retry every "
                           "'retry' seconds) or error (configure fails)")
                 .one_of({"wait", "error"}),
             Param::real("retry", 2.0, "seconds between attempts to open the camera while waiting")
                 .range(0.1, 600)
                 .unit("s")},
        .topics = {beckon::writes<sensor_msgs_msg_dds__PointCloud2_>(
            "cloud", "sensors/cloud", beckon::Qos::sensor,
            "one organised 640x480 cloud per depth frame (30 Hz / decimation), point_step 16")}};
  }

  void on_configure() override {
    uri_ = param<std::string>("device");
    decimation_ = param<std::int64_t>("decimation");
    frame_id_ = param<std::string>("frame_id");
    mirrored_ = param<bool>("mirrored");
    wait_ = param<std::string>("missing_device") == "wait";
    retry_ = beckon::to_nanoseconds(param<double>("retry"));
    out_ = publisher<sensor_msgs_msg_dds__PointCloud2_>("cloud");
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
    reader_ = std::jthread(
        [this, activation = activation_](std::stop_token stop) { run(stop, activation); });
  }
  void on_deactivate() override { stop_reader(); }
  void on_cleanup() override { release(); }
  void on_shutdown() override { release(); }
  bool on_error() override {
    release();
    return true;
  }

 private:
  bool open(std::string& why) {
    last_attempt_ = SteadyClock::now();
    try {
      camera_ = std::make_unique<Camera>(uri_);
    } catch (const std::exception& e) {
      why = e.what();
      return false;
    }
    log_info("depth clouds from ", camera_->device(), ": 640x480 at ", camera_->fps(), " Hz / ",
             decimation_, ", fov ", camera_->optics().horizontal_fov, " x ",
             camera_->optics().vertical_fov, " rad");
    if (camera_->stream_mirrored() != mirrored_)
      log_warn("the depth stream says it is ", camera_->stream_mirrored() ? "" : "not ",
               "mirrored, but 'mirrored' is ", mirrored_ ? "true" : "false",
               ": y may point the wrong way (skeleton.openni2 needs the same setting)");
    last_error_.clear();
    return true;
  }

  void report(const std::string& why) {
    if (why == last_error_) return;
    last_error_ = why;
    log_error(why, "; retrying every ", std::chrono::duration<double>(retry_).count(),
              " s (missing_device: wait)");
  }

  // The reader thread, from activate to deactivate; it alone touches camera_ while it runs.
  void run(const std::stop_token& stop, std::uint64_t activation) {
    std::mutex sleep_mutex;
    std::condition_variable_any sleep_cv;
    while (!stop.stop_requested()) {
      if (!camera_) {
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
        camera_->start();
        // A short wait, so that deactivate is never held up by a camera that went quiet.
        if (const Camera::Frame frame = camera_->next(100)) handle(*frame);
      } catch (const std::exception& e) {
        const std::string why = e.what();
        camera_.reset();
        if (!wait_) {
          post([this, activation, why] {
            if (active_ && activation == activation_) throw std::runtime_error(why);
          });
          return;
        }
        report(why);
      }
    }
    if (camera_) camera_->stop();
  }

  void handle(const OniFrame& frame) {
    if (frames_++ % static_cast<std::uint64_t>(decimation_) != 0) return;
    if (frame.width != kWidth || frame.height != kHeight || !frame.data) {
      log_warn("skipped a depth frame of ", frame.width, "x", frame.height, " (expected 640x480)");
      return;
    }
    const DepthImage depth{
        static_cast<const std::uint16_t*>(frame.data), static_cast<std::uint32_t>(frame.width),
        static_cast<std::uint32_t>(frame.height),
        static_cast<std::size_t>(frame.stride > 0 ? frame.stride : 2 * frame.width),
        camera_->metres_per_unit()};
    Optics optics = camera_->optics();
    optics.mirrored = mirrored_;
    const beckon::Sample<sensor_msgs_msg_dds__PointCloud2_> msg = beckon::cloud::to_pointcloud2(
        beckon::cloud_openni2::depth_to_cloud(depth, optics), frame_id_, now_ns());
    if (!out_.publish(*msg) && !publish_failed_) {
      log_warn("could not publish a cloud (further failures are not logged)");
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
    camera_.reset();
  }

  std::string uri_, frame_id_;
  std::int64_t decimation_ = 1;
  bool mirrored_ = false, wait_ = true;
  beckon::nanoseconds retry_{beckon::to_nanoseconds(2)};
  beckon::Publisher<sensor_msgs_msg_dds__PointCloud2_> out_;
  std::unique_ptr<Camera> camera_;  // configure to cleanup; the reader thread's while it runs
  std::uint64_t frames_ = 0;        // depth frames read (for decimation)
  SteadyClock::time_point last_attempt_{};
  std::string last_error_;
  bool publish_failed_ = false;
  bool active_ = false;           // executor thread
  std::uint64_t activation_ = 0;  // executor thread: a failure posted by an older thread is stale
  std::jthread reader_;           // last: stopped and joined before anything it uses is destroyed
};

}  // namespace

BECKON_PLUGIN(CloudOpenNi2)
