// cloud.synthetic: a Kinect v1 that sees a synthetic person (lib/handsynth) show a script of hand
// poses: each frame one Skeleton on humans/bodies/skeleton and the organised 640x480 depth cloud
// on sensors/cloud, stamped alike, as skeleton.openni2 and cloud.openni2 publish a real camera.
// For demos, scenarios and soak tests where no camera and no person are at hand.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "beckon/cloud/pointcloud2.hpp"
#include "beckon/handsynth/handsynth.hpp"
#include "beckon/files/files.hpp"
#include "beckon/plugin.hpp"
#include "beckon/skeleton/joints.hpp"

#ifndef BECKON_SYNTHETIC_SCRIPT_DIRS
#error "BECKON_SYNTHETIC_SCRIPT_DIRS must name the folders of the shipped scripts"
#endif

namespace {

namespace fs = std::filesystem;
namespace hs = beckon::handsynth;
namespace pt = beckon::pointing;

constexpr const char* kShippedScript = "experiment4.yaml";

// One step of a script: `frames` frames of one hand showing a pose in a zone (rising by rise_cm
// over the step), or resting below the hips.
struct Step {
  pt::Side hand = pt::Side::right;
  std::optional<hs::Pose> pose;  // empty: the hand rests
  pt::Zone zone = pt::Zone::neck_to_hips;
  int frames = 6;
  double rise_cm = 0;    // over the step, from the zone's height
  double offset_cm = 0;  // above the zone's height throughout
  double idle_s = 0;     // > 0: a placeholder for this long of non-command movement (idle_steps)
  int line = 0;
};

// Hand movement that is no command, for measuring false commands: either hand, in either zone,
// moving up or down, showing poses outside the shipped machine's vocabulary (three, thumbs-up,
// pointing) or hanging at rest, for 0.5 to 3 s each. Seeded: the same seed, the same movement.
std::vector<Step> idle_steps(double seconds, double rate_hz, std::mt19937_64& rng) {
  static constexpr std::array kPoses = {hs::Pose::three, hs::Pose::thumbs_up, hs::Pose::pointing};
  std::uniform_int_distribution<int> frames(static_cast<int>(std::ceil(0.5 * rate_hz)),
                                            static_cast<int>(std::ceil(3 * rate_hz)));
  std::uniform_int_distribution<int> choice(0, 3);  // the three poses, or rest
  std::uniform_real_distribution<double> rise(-15, 15), offset(-8, 8), coin(0, 1);
  std::vector<Step> out;
  for (int total = 0; total < seconds * rate_hz;) {
    Step s;
    s.hand = coin(rng) < 0.5 ? pt::Side::left : pt::Side::right;
    if (const int c = choice(rng); c < 3) s.pose = kPoses[static_cast<std::size_t>(c)];
    s.zone = coin(rng) < 0.7 ? pt::Zone::neck_to_hips : pt::Zone::above_neck;
    s.frames = frames(rng);
    s.rise_cm = rise(rng);
    s.offset_cm = offset(rng);
    total += s.frames;
    out.push_back(s);
  }
  return out;
}

fs::path script_path(const std::string& configured) {
  if (!configured.empty()) return configured;
  if (auto found = beckon::files::find_in_folders(BECKON_SYNTHETIC_SCRIPT_DIRS, kShippedScript)) return *found;
  throw std::runtime_error(std::string("parameter 'script' is empty and the shipped ") + kShippedScript +
                           " was not found in " + BECKON_SYNTHETIC_SCRIPT_DIRS);
}

std::vector<Step> read_script(const fs::path& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  const YAML::Node steps = root["steps"];
  if (!steps || !steps.IsSequence() || steps.size() == 0)
    throw std::runtime_error(file.string() + ": no 'steps' list");
  std::vector<Step> out;
  for (const YAML::Node& n : steps) {
    Step s;
    s.line = n.Mark().line + 1;
    const auto where = [&](const std::string& what) {
      return std::runtime_error(file.string() + ":" + std::to_string(s.line) + ": " + what);
    };
    if (!n.IsMap())
      throw where("a step is a map: {hand: left, pose: five, zone: neck_to_hips, frames: 6}");
    if (n["idle"]) {  // {idle: 600}: ten minutes of hand movement that is no command
      if (n.size() != 1) throw where("an idle step has only 'idle' (seconds)");
      try {
        s.idle_s = n["idle"].as<double>();
      } catch (const YAML::Exception&) {
        s.idle_s = -1;
      }
      if (!(s.idle_s > 0 && s.idle_s <= 24 * 3600)) throw where("idle is seconds, more than 0 and at most a day");
      out.push_back(s);
      continue;
    }
    for (const auto& kv : n) {
      const std::string key = kv.first.as<std::string>();
      if (key != "hand" && key != "pose" && key != "zone" && key != "frames" && key != "rise_cm" &&
          key != "offset_cm")
        throw where("unknown key '" + key + "' (hand, pose, zone, frames, rise_cm, offset_cm; or idle)");
    }
    const auto side = pt::parse_side(n["hand"] ? n["hand"].as<std::string>() : "");
    if (!side) throw where("hand must be left or right");
    s.hand = *side;
    const std::string pose = n["pose"] ? n["pose"].as<std::string>() : "";
    if (pose != "rest") {
      s.pose = hs::parse_pose(pose);
      if (!s.pose)
        throw where("pose '" + pose +
                    "': rest, closed, one, victory, three, five, thumbs_up or pointing");
    }
    if (n["zone"]) {
      const auto zone = pt::parse_zone(n["zone"].as<std::string>());
      if (!zone || *zone == pt::Zone::unknown || *zone == pt::Zone::below_hips)
        throw where("zone must be above_neck or neck_to_hips (a resting hand is pose: rest)");
      s.zone = *zone;
    }
    try {
      if (n["frames"]) s.frames = n["frames"].as<int>();
      if (n["rise_cm"]) s.rise_cm = n["rise_cm"].as<double>();
      if (n["offset_cm"]) s.offset_cm = n["offset_cm"].as<double>();
    } catch (const YAML::Exception&) {
      throw where("frames is a whole number, rise_cm a number");
    }
    if (s.frames < 1 || s.frames > 100000) throw where("frames must be 1 .. 100000");
    if (!std::isfinite(s.rise_cm) || std::abs(s.rise_cm) > 60 || !std::isfinite(s.offset_cm) ||
        std::abs(s.offset_cm) > 60)
      throw where("rise_cm and offset_cm must be within +-60");
    out.push_back(s);
  }
  return out;
}

}  // namespace

class CloudSynthetic : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "cloud.synthetic",
        .kind = beckon::Kind::sensor,
        .version = "1.0.0",
        .description =
            "A synthetic Kinect v1 (lib/handsynth): a person showing a script of hand poses, "
            "published as Skeleton frames and organised 640x480 depth clouds with the sensor's "
            "quantisation, noise and dropout.",
        .license = "Apache-2.0",
        .params =
            {Param::path("script", "",
                         "steps: {hand, pose (or rest), zone, frames, rise_cm, offset_cm} or {idle: seconds}; empty = "
                         "the shipped configs/charlie/experiment4.yaml"),
             Param::integer("person", 900, "seed of the synthetic person").range(0, 1e9),
             Param::integer("seed", 1, "seed of the captures' variation and noise").range(0, 1e9),
             Param::real("rate", 10, "frames per second").range(0.5, 30).unit("Hz"),
             Param::real("distance", 1.6, "sensor to the person's torso").range(1.1, 3).unit("m"),
             Param::real("joint_jitter", 0.005,
                         "the skeleton's hand, wrist and elbow: random error per frame (sigma)")
                 .range(0, 0.1)
                 .unit("m"),
             Param::real("joint_offset", 0.02,
                         "the hand joint's steady error (sigma per axis, drawn once)")
                 .range(0, 0.1)
                 .unit("m"),
             Param::boolean("loop", false, "start the script again at its end"),
             Param::string("frame_id", "openni2_depth", "frame of both outputs"),
             Param::string("body_id", "1", "the person's body id")},
        .topics = {beckon::writes<beckon_msg_Skeleton>("skeleton", "humans/bodies/skeleton",
                                                       beckon::Qos::sensor, "the person's joints"),
                   beckon::writes<sensor_msgs_msg_dds__PointCloud2_>(
                       "cloud", "sensors/cloud", beckon::Qos::sensor,
                       "640x480 organised depth cloud, REP 103, metres")}};
  }

  void on_configure() override {
    const fs::path file = script_path(param<std::string>("script"));
    person_ = hs::random_person(static_cast<std::uint64_t>(param<std::int64_t>("person")));
    rng_.seed(static_cast<std::uint64_t>(param<std::int64_t>("seed")));
    period_ = beckon::to_nanoseconds(1.0 / param<double>("rate"));
    steps_.clear();
    for (const Step& s : read_script(file)) {
      if (s.idle_s <= 0) {
        steps_.push_back(s);
        continue;
      }
      const std::vector<Step> idle = idle_steps(s.idle_s, param<double>("rate"), rng_);
      steps_.insert(steps_.end(), idle.begin(), idle.end());
    }
    distance_ = param<double>("distance");
    loop_ = param<bool>("loop");
    frame_id_ = param<std::string>("frame_id");
    body_id_ = param<std::string>("body_id");
    // The person's joints, from one plain capture: the zones' heights come from them.
    hs::Scene probe = hs::random_scene(person_, hs::Pose::five, pt::Side::right, rng_);
    place(probe);
    const hs::Frame f = hs::render(probe, rng_);
    sensor_.hand_joint_sigma_m = param<double>("joint_jitter");
    std::normal_distribution<double> offset(0.0, param<double>("joint_offset"));
    joint_offset_ = {static_cast<float>(offset(rng_)), static_cast<float>(offset(rng_)),
                     static_cast<float>(offset(rng_))};
    neck_z_ = f.neck.z;
    hips_z_ = f.hip_center.z;
    head_z_ = f.head.z;
    int frames = 0;
    for (const Step& s : steps_) frames += s.frames;
    log_info(steps_.size(), " steps, ", frames, " frames from ", file.string(), "; neck at ",
             neck_z_, " m, hips at ", hips_z_, " m");
    skeleton_ = publisher<beckon_msg_Skeleton>("skeleton");
    cloud_ = publisher<sensor_msgs_msg_dds__PointCloud2_>("cloud");
  }

  void on_activate() override {
    step_ = 0;
    frame_in_step_ = 0;
    tick_ = every(period_, [this] { on_tick(); });
  }
  void on_deactivate() override { tick_ = {}; }

 private:
  void on_tick() {
    if (step_ >= steps_.size()) {
      if (!loop_) {
        tick_ = {};
        log_info("script done");
        input_finished();
        return;
      }
      step_ = 0;
    }
    const Step& s = steps_[step_];
    publish(render(s, s.frames > 1 ? double(frame_in_step_) / (s.frames - 1) : 0.0));
    if (++frame_in_step_ >= s.frames) ++step_, frame_in_step_ = 0;
  }

  // One camera, one person standing still in front of it: only the hands and their poses vary
  // (random_scene would also move the camera and the person between captures).
  void place(hs::Scene& scene) const {
    scene.distance_m = distance_;
    scene.sensor_height_m = 1.0;
    scene.lateral_m = 0;
    scene.body_yaw_deg = 0;
    scene.wall_gap_m = 1.5;
    scene.wall_yaw_deg = 0;
  }

  hs::Frame render(const Step& s, double progress) {
    hs::Scene scene = hs::random_scene(person_, s.pose.value_or(hs::Pose::five), s.hand, rng_);
    place(scene);
    if (!s.pose) {
      scene.hand_height_m = hips_z_ - 0.22;  // hanging by the thigh
      scene.hand_forward_m = 0.08;
    } else if (s.zone == pt::Zone::above_neck) {
      scene.hand_height_m =
          std::min(neck_z_ + 0.12, head_z_) + (s.offset_cm + s.rise_cm * progress) / 100.0;
    } else {
      scene.hand_height_m =
          0.5 * (neck_z_ + hips_z_) + (s.offset_cm + s.rise_cm * progress) / 100.0;
    }
    hs::Frame f = hs::render(scene, sensor_, rng_);
    // A tracker's hand joint: off by about the same amount frame after frame, plus a little
    // jitter (render's own error is per frame and would be jitter only).
    const auto shift = [&](beckon::geometry::Point3f& p) {
      p.x += joint_offset_.x, p.y += joint_offset_.y, p.z += joint_offset_.z;
    };
    shift(f.hand_joint);
    return f;
  }

  void publish(const hs::Frame& f) {
    const std::int64_t stamp = now_ns();
    beckon::Sample<beckon_msg_Skeleton> s;
    beckon::set_stamp(s->header, stamp, frame_id_);
    beckon::assign(s->body_id, body_id_);
    beckon::assign(s->source, name());
    s->frame_index = frame_index_++;
    const std::string side = pt::to_string(steps_[std::min(step_, steps_.size() - 1)].hand);
    const auto v = [](const beckon::geometry::Point3f& p) {
      return beckon::skeleton::JointValue{p.x, p.y, p.z, 1.0};
    };
    const std::string hand = side + "_hand", wrist = side + "_wrist", elbow = side + "_elbow",
                      shoulder = side + "_shoulder";
    beckon::skeleton::assign_joints(*s,
                                    {hand, wrist, elbow, shoulder, "neck", "head", "hip_center"},
                                    {v(f.hand_joint), v(f.wrist), v(f.elbow), v(f.shoulder),
                                     v(f.neck), v(f.head), v(f.hip_center)});
    if (!skeleton_.publish(*s)) log_warn("could not publish a skeleton");
    if (!cloud_.publish(*beckon::cloud::to_pointcloud2(f.cloud, frame_id_, stamp)))
      log_warn("could not publish a cloud");
  }

  std::vector<Step> steps_;
  hs::Person person_;
  hs::Sensor sensor_;
  beckon::geometry::Point3f joint_offset_;
  std::mt19937_64 rng_;
  beckon::nanoseconds period_{100'000'000};
  double distance_ = 1.6, neck_z_ = 0, hips_z_ = 0, head_z_ = 0;
  bool loop_ = false;
  std::string frame_id_, body_id_;
  std::size_t step_ = 0;
  int frame_in_step_ = 0;
  std::uint64_t frame_index_ = 0;
  beckon::Publisher<beckon_msg_Skeleton> skeleton_;
  beckon::Publisher<sensor_msgs_msg_dds__PointCloud2_> cloud_;
  beckon::Timer tick_;
};

BECKON_PLUGIN(CloudSynthetic)
