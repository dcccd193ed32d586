// fusion.grounding: seed 003's deictic grounding on the bus. Skeletons give a pointing ray per
// frame, whose P(target | pose) over the world (world.objects) is worked out as the frame
// arrives; when an intent with a referring expression comes ("go to that one", "the red box"),
// the interest from the start to the end of its words picks the objects pointed at, the words
// ground among them (lib/deixis), and the command goes on with the target. When it cannot tell,
// it asks through output.espeak and takes the answer by speech or by pointing, or gives up.
#include "beckon/deixis/grounding.hpp"

#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "beckon/deixis/history.hpp"
#include "beckon/deixis/world_msgs.hpp"
#include "beckon/geometry/ros.hpp"
#include "beckon/plugin.hpp"
#include "beckon/pointing/bodies.hpp"
#include "beckon/pointing/body.hpp"
#include "beckon/text/format.hpp"

namespace {

namespace dx = beckon::deixis;
namespace pt = beckon::pointing;
using dx::Vec3;

constexpr std::size_t kMaxBodies = 8;

// Slots that say something about which object is meant.
bool refers(const beckon::Slots& slots, const std::vector<std::string>& attribute_keys) {
  for (const auto& [key, value] : slots) {
    if (key == "object" || key == "deixis" || key == "place" || key == "side" || key == "ordinal" ||
        key == "color")
      return true;
    for (const auto& a : attribute_keys)
      if (key == a) return true;
  }
  return false;
}

// A rigid placement on the floor plane: the sensor in the world (or on the robot).
struct Placement {
  double x = 0, y = 0, z = 0, yaw = 0;
  Vec3 apply(const Vec3& p) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {x + c * p.x - s * p.y, y + s * p.x + c * p.y, z + p.z};
  }
  Vec3 rotate(const Vec3& v) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {c * v.x - s * v.y, s * v.x + c * v.y, v.z};
  }
  Placement then(const Placement& inner) const {  // this ∘ inner
    const Vec3 t = apply({inner.x, inner.y, inner.z});
    return {t.x, t.y, t.z, yaw + inner.yaw};
  }
};

}  // namespace

class FusionGrounding : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    using beckon::Qos;
    return {
        .name = "fusion.grounding",
        .kind = beckon::Kind::fusion,
        .version = "1.0.0",
        .description =
            "Seed 003's deictic grounding: pointing rays from skeletons, P(target | pose) over "
            "the world model with a 30 degree cull, interest over the words' time, referring "
            "expressions (that one, the red one, the box on the left, the second chair, there) "
            "grounded among the objects pointed at; asks when it cannot tell.",
        .license = "Apache-2.0",
        .params =
            {Param::real("sigma_deg", 29, "Gaussian width of P(target | pose) (seed 003: ~29)")
                 .range(0.5, 90)
                 .unit("deg"),
             Param::real("cull_deg", 30, "objects farther from the ray get no probability")
                 .range(1, 180)
                 .unit("deg"),
             Param::string("aim", "nearest_point", "angle to an object's nearest point or centre")
                 .one_of({"nearest_point", "centre"}),
             Param::string("ray", "shoulder-elbow-wrist", "joints that make the pointing ray")
                 .one_of({"shoulder-wrist", "elbow-wrist", "shoulder-elbow-wrist"}),
             Param::real("interest_threshold", 0.3,
                         "seconds of interest for an object to count as pointed at (seed 003)")
                 .range(0, 10)
                 .unit("s"),
             Param::real("margin", 0.2,
                         "ask when the runner-up's share of interest is within this of the best")
                 .range(0, 1),
             Param::real("typed_window", 3,
                         "words without timings (typed): interest over this long before them")
                 .range(0.1, 30)
                 .unit("s"),
             Param::real("answer_timeout", 8, "no answer to a question for this long: give up")
                 .range(0.5, 120)
                 .unit("s"),
             Param::real("answer_pointing", 1.0,
                         "pointing at one candidate for this many seconds of interest answers")
                 .range(0.1, 10)
                 .unit("s"),
             Param::string("answer_action", "answer",
                           "intent action of an answer (\"the red one\"); any intent with a "
                           "referring expression answers too"),
             Param::list("attributes", beckon::Json::array({"colour", "size", "material", "shape"}),
                         "slot names that are object attributes"),
             Param::boolean("pass_through", true,
                            "forward intents without a referring expression unchanged"),
             Param::list("goal_actions", beckon::Json::array(),
                         "actions whose grounded point is also sent as a navigation goal"),
             Param::list("sensor_pose", beckon::Json::array({0, 0, 0, 0}),
                         "[x, y, z, yaw_deg] of the skeleton sensor in the world frame (or on the "
                         "robot with sensor_on_robot)"),
             Param::boolean("sensor_on_robot", false,
                            "sensor_pose is on the robot: compose it with the odometry pose"),
             Param::real("floor_z", 0, "height of the floor in the world frame").unit("m"),
             Param::real("stop_short", 0.5,
                         "drive to this distance from an object (relative angle and distance)")
                 .range(0, 10)
                 .unit("m"),
             Param::real("min_confidence", 0.5, "joints below it count as missing").range(0, 1)},
        .topics = {
            beckon::reads<beckon_msg_Intent>("intent", "beckon/intent", Qos::command,
                                             "intents, some with referring slots"),
            beckon::reads<beckon_msg_Skeleton>("skeleton", "humans/bodies/skeleton", Qos::sensor,
                                               "bodies whose arms point"),
            beckon::reads<beckon_msg_World>("world", "beckon/world", Qos::state,
                                            "the world model (world.objects)"),
            beckon::reads<nav_msgs_msg_dds__Odometry_>(
                "odom", "rt/odom", Qos::sensor,
                "robot pose in the world frame, for angle and distance to the target"),
            beckon::reads<beckon_msg_SpeakingState>(
                "speaking", "beckon/speaking", Qos::state,
                "while the robot speaks (output.espeak) the answer's time does not run"),
            beckon::writes<beckon_msg_Intent>("command", "beckon/command", Qos::command,
                                              "grounded commands (target, x, y, z, probability)"),
            beckon::writes<geometry_msgs_msg_dds__PoseStamped_>(
                "goal", "beckon/goal", Qos::command, "navigation goals for goal_actions"),
            beckon::writes<std_msgs_msg_dds__String_>("say", "rt/beckon/say", Qos::command,
                                                      "questions and replies (output.espeak)"),
            beckon::writes<beckon_msg_Clarification>("dialogue", "beckon/clarification", Qos::state,
                                                     "the clarification's state")}};
  }

  void on_configure() override {
    options_.sigma_deg = param<double>("sigma_deg");
    options_.cull_deg = param<double>("cull_deg");
    options_.aim = param<std::string>("aim") == "centre" ? dx::Aim::centre : dx::Aim::nearest_point;
    ray_kind_ = *dx::parse_ray_kind(param<std::string>("ray"));
    grounding_.interest_threshold_s = param<double>("interest_threshold");
    grounding_.margin = param<double>("margin");
    typed_window_s_ = param<double>("typed_window");
    answer_timeout_ = beckon::to_nanoseconds(param<double>("answer_timeout"));
    answer_pointing_s_ = param<double>("answer_pointing");
    answer_action_ = param<std::string>("answer_action");
    attribute_keys_ = param<std::vector<std::string>>("attributes");
    pass_through_ = param<bool>("pass_through");
    goal_actions_ = param<std::vector<std::string>>("goal_actions");
    const auto pose = param<std::vector<double>>("sensor_pose");
    if (pose.size() != 4) throw std::runtime_error("sensor_pose must be [x, y, z, yaw_deg]");
    sensor_ = {pose[0], pose[1], pose[2], pose[3] * std::numbers::pi / 180};
    sensor_on_robot_ = param<bool>("sensor_on_robot");
    floor_z_ = param<double>("floor_z");
    stop_short_ = param<double>("stop_short");
    min_confidence_ = param<double>("min_confidence");
    world_ = {};
    bodies_.clear();
    robot_.reset();
    pending_.reset();
    last_viewpoint_.reset();
    warned_no_pose_ = robot_speaking_ = false;

    command_ = publisher<beckon_msg_Intent>("command");
    goal_ = publisher<geometry_msgs_msg_dds__PoseStamped_>("goal");
    say_ = publisher<std_msgs_msg_dds__String_>("say");
    dialogue_ = publisher<beckon_msg_Clarification>("dialogue");
    subscribe<beckon_msg_World>("world", [this](const beckon_msg_World& w) { on_world(w); });
    subscribe<nav_msgs_msg_dds__Odometry_>(
        "odom", [this](const nav_msgs_msg_dds__Odometry_& o) { on_odometry(o); });
    subscribe<beckon_msg_Skeleton>("skeleton",
                                   [this](const beckon_msg_Skeleton& s) { on_skeleton(s); });
    subscribe<beckon_msg_Intent>("intent", [this](const beckon_msg_Intent& i) { on_intent(i); });
    subscribe<beckon_msg_SpeakingState>("speaking", [this](const beckon_msg_SpeakingState& s) {
      // The person answers once the question has been heard: the time runs from its end.
      robot_speaking_ = s.speaking;
      if (!pending_) return;
      if (s.speaking)
        timeout_ = {};
      else
        start_answer_time();
    });
  }

  void on_activate() override { publish_state("idle", {}, {}, "", "", ""); }
  void on_deactivate() override {
    timeout_ = {};
    pending_.reset();
  }

 private:
  struct Command {
    std::string action, text;
    beckon::Slots slots;
    double confidence = 0;
    std::vector<std::string> modalities;
  };
  // A fresh pointing that answers a question: it counts only once the arm was down after the
  // question (the gesture that made the robot ask is not its answer), per person.
  struct AnswerGesture {
    bool lowered = false;
    dx::Interest interest{0.5};  // over the candidates
  };
  struct Pending {
    Command command;
    std::vector<std::string> candidates;
    std::map<std::string, AnswerGesture> gestures;  // by body id
  };

  // --- inputs ---------------------------------------------------------------------------
  void on_world(const beckon_msg_World& w) {
    dx::World world;
    world.frame = std::string(beckon::str(w.header.frame_id_));
    for (dx::Object& o : dx::objects_of(w)) {
      if (const std::string problem = dx::object_problem(o); !problem.empty()) {
        reject("world", problem);
        continue;
      }
      world.objects.push_back(std::move(o));
    }
    world_ = std::move(world);
    log_info("world: ", world_.objects.size(), " objects in frame ", world_.frame);
  }

  void on_odometry(const nav_msgs_msg_dds__Odometry_& o) {
    std::string why;
    const auto pose =
        beckon::geometry::planar_pose(o, world_.frame.empty() ? "map" : world_.frame, &why);
    if (!pose) {
      reject("odom", why);
      return;
    }
    robot_ = Placement{pose->x, pose->y, 0, pose->yaw};
  }

  // The sensor's placement in the world now; unknown while a sensor on the robot has no pose.
  std::optional<Placement> sensor_in_world() const {
    if (!sensor_on_robot_) return sensor_;
    if (!robot_) return std::nullopt;
    return robot_->then(sensor_);
  }

  void on_skeleton(const beckon_msg_Skeleton& s) {
    const pt::Body body = pt::body_of(s);
    const double t = static_cast<double>(body.time_ns) * 1e-9;
    const std::optional<Placement> sensor = sensor_in_world();
    if (!sensor && !warned_no_pose_) {
      log_warn("the camera is on the robot and there is no robot pose in frame ", world_.frame,
               " yet: nobody's pointing counts until there is");
      warned_no_pose_ = true;
    }
    std::optional<dx::Ray> ray = sensor ? pointing_ray(body) : std::nullopt;
    if (ray) ray = dx::Ray{sensor->apply(ray->origin), sensor->rotate(ray->direction)};
    std::optional<Vec3> eyes;
    for (const pt::Joint* j : {&body.head, &body.neck})
      if (sensor && !eyes && j->usable(min_confidence_)) eyes = sensor->apply(j->position());
    if (eyes) last_viewpoint_ = eyes;
    const std::string body_id(beckon::str(s.body_id));
    dx::PointingHistory& history = bodies_.of(body_id, [] { return dx::PointingHistory(20, 0.5); });
    history.add(t, ray, eyes, world_, options_, floor_z_);
    if (pending_) answer_by_pointing(body_id, t, ray);
  }

  // The arm that points (extended and raised; the more raised when both do), as a ray.
  std::optional<dx::Ray> pointing_ray(const pt::Body& body) const {
    pt::Options arm_options;
    arm_options.min_confidence = min_confidence_;
    const pt::ArmPose left = pt::measure_arm(body.left, arm_options);
    const pt::ArmPose right = pt::measure_arm(body.right, arm_options);
    const pt::Arm* arm = nullptr;
    if (left.pointing && (!right.pointing || left.raise >= right.raise))
      arm = &body.left;
    else if (right.pointing)
      arm = &body.right;
    if (!arm) return std::nullopt;
    const Vec3 shoulder = arm->shoulder.position(), elbow = arm->elbow.position(),
               wrist = pt::hand_or_wrist(*arm, min_confidence_).position();
    switch (ray_kind_) {
      case dx::RayKind::shoulder_wrist:
        return dx::ray_through(shoulder, wrist);
      case dx::RayKind::elbow_wrist:
        return dx::ray_through(elbow, wrist);
      default:
        return dx::fitted_ray(shoulder, elbow, wrist);
    }
  }

  void on_intent(const beckon_msg_Intent& intent) {
    Command c{std::string(beckon::str(intent.action)), std::string(beckon::str(intent.text)),
              beckon::slots_of(intent.slots), intent.confidence,
              beckon::strings_of(intent.modalities)};
    const bool referring = refers(c.slots, attribute_keys_);
    if (pending_ && (referring || c.action == answer_action_) && c.action != "stop") {
      answer_by_words(intent, c);
      return;
    }
    if (c.action == answer_action_) {  // an answer, and nothing is asked (any more)
      log_info("an answer with nothing asked: '", c.text, "'");
      return;
    }
    if (!referring) {
      // Another command while asking: the question's command is dropped, so an answer later
      // cannot run it after this newer one.
      if (pending_) finish("gave_up", "", "a new command: '" + c.text + "'", "");
      if (pass_through_ || c.action == "stop") send(c, {});  // a stop always goes on
      return;
    }
    if (pending_) finish("gave_up", "", "a new command: '" + c.text + "'", "");
    const auto [t0, t1] = word_times(intent);
    dx::PointingHistory::Window w = window(t0, t1);
    if (!w.viewpoint) w.viewpoint = viewpoint_fallback();
    const dx::Referent words = dx::referent_from_slots(c.slots, attribute_keys_);
    dx::Grounding g = dx::ground(words, world_, w.interest, w.floor, w.viewpoint, grounding_);
    if (g.outcome == dx::Outcome::none && w.pointing_frames > 0 &&
        g.reason.starts_with("no pointing"))
      g.reason = words.place ? "the pointing meets neither the floor nor an object"
                             : "nothing is near where you point";
    log_info("'", c.text, "': ", dx::to_string(g.outcome), g.target.empty() ? "" : " " + g.target,
             g.reason.empty() ? "" : " (" + g.reason + ")", "; ", w.pointing_frames, " of ",
             w.frames, " frames pointing");
    act(c, g, w.viewpoint);
  }

  // Where left and right are judged from when nobody was seen during the words: the last person
  // seen, else the robot (at a person's eye height); unknown otherwise.
  std::optional<Vec3> viewpoint_fallback() const {
    if (last_viewpoint_) return last_viewpoint_;
    if (robot_) return Vec3{robot_->x, robot_->y, floor_z_ + 1.6};
    return std::nullopt;
  }

  // When the words were said: speech has its times; typed words the typed_window before them.
  std::pair<double, double> word_times(const beckon_msg_Intent& intent) const {
    if (intent.speech_start_ns > 0 && intent.speech_end_ns >= intent.speech_start_ns)
      return {static_cast<double>(intent.speech_start_ns) * 1e-9,
              static_cast<double>(intent.speech_end_ns) * 1e-9};
    std::int64_t end = beckon::stamp_ns(intent.header);
    if (end <= 0) end = now_ns();
    const double t1 = static_cast<double>(end) * 1e-9;
    return {t1 - typed_window_s_, t1};
  }

  // The body that pointed most in the window (the speaker, when only one does).
  dx::PointingHistory::Window window(double t0, double t1) const {
    dx::PointingHistory::Window best;
    bodies_.for_each([&](const std::string&, const dx::PointingHistory& history) {
      dx::PointingHistory::Window w = history.between(t0, t1);
      if (w.pointing_frames > best.pointing_frames || (best.frames == 0 && w.frames > 0))
        best = std::move(w);
    });
    return best;
  }

  // --- decisions ------------------------------------------------------------------------
  void act(const Command& c, const dx::Grounding& g, const std::optional<Vec3>& viewpoint) {
    switch (g.outcome) {
      case dx::Outcome::object:
      case dx::Outcome::place:
        execute(c, g);
        break;
      case dx::Outcome::ask:
        ask(c, g.candidates, g.reason, viewpoint);
        break;
      case dx::Outcome::none:
        say("I cannot tell what you mean: " + g.reason + ".");
        publish_state("gave_up", {}, {}, "", g.reason, c.text);
        break;
    }
  }

  void ask(const Command& c, const std::vector<std::string>& candidates, const std::string& reason,
           const std::optional<Vec3>& viewpoint) {
    const std::string question = dx::question_between(
        dx::distinguishing_names(world_, candidates, viewpoint.value_or(Vec3{})));
    pending_ = Pending{c, candidates, {}};
    say(question);
    publish_state("asking", question, candidates, "", reason, c.text);
    start_answer_time();
  }

  void start_answer_time() {
    timeout_ = after(answer_timeout_, [this] {
      if (!pending_) return;
      say("I did not get which one, so I do nothing. Please say it again.");
      finish("gave_up", "", "no answer in time", "");
    });
  }

  void answer_by_words(const beckon_msg_Intent& intent, const Command& answer) {
    const auto [t0, t1] = word_times(intent);
    dx::PointingHistory::Window w = window(t0, t1);
    if (!w.viewpoint) w.viewpoint = viewpoint_fallback();
    const dx::World among = candidates_world();
    const dx::Referent words = dx::referent_from_slots(answer.slots, attribute_keys_);
    const dx::Grounding g =
        dx::ground(words, among, w.interest, std::nullopt, w.viewpoint, grounding_);
    log_info("answer '", answer.text, "': ", dx::to_string(g.outcome), " ", g.target);
    if (g.outcome == dx::Outcome::object) {
      resolve(g, "speech");
    } else if (g.outcome == dx::Outcome::ask && g.candidates.size() < pending_->candidates.size()) {
      const Command c = pending_->command;
      ask(c, g.candidates, "the answer still fits " + std::to_string(g.candidates.size()),
          w.viewpoint);
    } else if (g.outcome == dx::Outcome::ask) {
      say(dx::question_between(
          dx::distinguishing_names(world_, pending_->candidates, w.viewpoint.value_or(Vec3{}))));
    } else {
      say("That is none of them, so I do nothing.");
      finish("gave_up", "", "the answer matched none of the candidates", "");
    }
  }

  void answer_by_pointing(const std::string& body_id, double t, const std::optional<dx::Ray>& ray) {
    if (pending_->gestures.size() >= kMaxBodies && !pending_->gestures.count(body_id)) return;
    AnswerGesture& gesture = pending_->gestures[body_id];
    if (!ray || robot_speaking_) {  // an arm down, or the question is still being said
      gesture.lowered = gesture.lowered || !ray;
      gesture.interest.gap();
      return;
    }
    if (!gesture.lowered) return;
    const dx::World among = candidates_world();
    std::vector<std::string> ids;
    for (const auto& o : among.objects) ids.push_back(o.id);
    gesture.interest.add(t, ids, dx::culled_probabilities(*ray, among.objects, options_));
    dx::GroundingOptions strict = grounding_;
    strict.interest_threshold_s = answer_pointing_s_;
    const dx::Grounding g = dx::ground(dx::Referent{}, among, gesture.interest.all(), std::nullopt,
                                       std::nullopt, strict);
    if (g.outcome == dx::Outcome::object) resolve(g, "pointing");
  }

  dx::World candidates_world() const {
    dx::World among;
    among.frame = world_.frame;
    for (const auto& id : pending_->candidates)
      if (const dx::Object* o = world_.find(id)) among.objects.push_back(*o);
    return among;
  }

  void resolve(const dx::Grounding& g, const std::string& by) {
    const Command c = pending_->command;
    finish("resolved", g.target, "answered by " + by, c.text);
    execute(c, g);
  }

  void finish(const std::string& state, const std::string& chosen, const std::string& reason,
              const std::string& text) {
    const std::vector<std::string> candidates =
        pending_ ? pending_->candidates : std::vector<std::string>{};
    const std::string words = text.empty() && pending_ ? pending_->command.text : text;
    pending_.reset();
    timeout_ = {};
    publish_state(state, "", candidates, chosen, reason, words);
  }

  void execute(const Command& c, const dx::Grounding& g) {
    beckon::Slots slots;
    for (const auto& kv : c.slots)
      if (kv.first != "angle" && kv.first != "distance") slots.push_back(kv);
    if (g.outcome == dx::Outcome::object) slots.emplace_back("target", g.target);
    slots.emplace_back("x", beckon::text::decimal(g.point.x, 3));
    slots.emplace_back("y", beckon::text::decimal(g.point.y, 3));
    slots.emplace_back("z", beckon::text::decimal(g.point.z, 3));
    slots.emplace_back("frame", world_.frame);
    slots.emplace_back("probability", beckon::text::decimal(g.probability, 3));
    if (robot_) {
      // Where the robot must turn and how far it must drive to stop short of the target.
      const double dx = g.point.x - robot_->x, dy = g.point.y - robot_->y;
      const double angle = std::remainder(std::atan2(dy, dx) - robot_->yaw, 2 * std::numbers::pi);
      const double short_of = g.outcome == dx::Outcome::object ? stop_short_ : 0.0;
      slots.emplace_back("angle", beckon::text::decimal(angle * 180 / std::numbers::pi, 2));
      slots.emplace_back("distance",
                         beckon::text::decimal(std::max(0.0, std::hypot(dx, dy) - short_of), 3));
    }
    Command out = c;
    out.slots = slots;
    out.confidence = c.confidence * g.probability;
    if (g.by_pointing &&
        std::find(out.modalities.begin(), out.modalities.end(), "pointing") == out.modalities.end())
      out.modalities.push_back("pointing");
    send(out, g);
    if (std::find(goal_actions_.begin(), goal_actions_.end(), c.action) != goal_actions_.end())
      send_goal(g);
  }

  // --- outputs --------------------------------------------------------------------------
  void send(const Command& c, const dx::Grounding& g) {
    beckon::Sample<beckon_msg_Intent> m;
    beckon::set_stamp(m->header, now_ns(), "");
    beckon::assign(m->action, c.action);
    beckon::assign(m->slots, c.slots);
    m->confidence = c.confidence;
    beckon::assign(m->modalities, c.modalities);
    beckon::assign(m->source, name());
    beckon::assign(m->text, c.text);
    if (!g.target.empty() || g.outcome == dx::Outcome::place) {
      std::string slot_text;
      for (const auto& [k, v] : c.slots) slot_text += " " + k + "=" + v;
      log_info("command ", c.action, slot_text);
    }
    if (!command_.publish(*m)) log_warn("could not publish a command");
  }

  void send_goal(const dx::Grounding& g) {
    beckon::Sample<geometry_msgs_msg_dds__PoseStamped_> m;
    beckon::set_stamp(m->header_, now_ns(), world_.frame);
    double x = g.point.x, y = g.point.y, yaw = 0;
    if (robot_) {
      const double dx = g.point.x - robot_->x, dy = g.point.y - robot_->y, d = std::hypot(dx, dy);
      yaw = std::atan2(dy, dx);
      const double short_of = g.outcome == dx::Outcome::object ? std::min(stop_short_, d) : 0.0;
      if (d > 0) x -= dx / d * short_of, y -= dy / d * short_of;
    }
    m->pose_.position_ = {x, y, 0};
    m->pose_.orientation_ = beckon::geometry::yaw_quaternion(yaw);
    if (!goal_.publish(*m)) log_warn("could not publish a goal");
  }

  void say(const std::string& text) {
    beckon::Sample<std_msgs_msg_dds__String_> m;
    beckon::assign(m->data_, text);
    log_info("say: ", text);
    if (!say_.publish(*m)) log_warn("could not publish what to say");
  }

  void publish_state(const std::string& state, const std::string& question,
                     const std::vector<std::string>& candidates, const std::string& chosen,
                     const std::string& reason, const std::string& text) {
    beckon::Sample<beckon_msg_Clarification> m;
    beckon::set_stamp(m->header, now_ns(), world_.frame);
    beckon::assign(m->state, state);
    beckon::assign(m->question, question);
    beckon::assign(m->candidates, candidates);
    beckon::assign(m->chosen, chosen);
    beckon::assign(m->reason, reason);
    beckon::assign(m->text, text);
    beckon::assign(m->source, name());
    if (!dialogue_.publish(*m)) log_warn("could not publish the dialogue state");
  }

  dx::Options options_;
  dx::RayKind ray_kind_ = dx::RayKind::shoulder_elbow_wrist;
  dx::GroundingOptions grounding_;
  double typed_window_s_ = 3, answer_pointing_s_ = 1, floor_z_ = 0, stop_short_ = 0.5,
         min_confidence_ = 0.5;
  beckon::nanoseconds answer_timeout_{8'000'000'000};
  std::string answer_action_;
  std::vector<std::string> attribute_keys_, goal_actions_;
  bool pass_through_ = true, sensor_on_robot_ = false, warned_no_pose_ = false,
       robot_speaking_ = false;
  std::optional<Vec3> last_viewpoint_;
  Placement sensor_;
  std::optional<Placement> robot_;
  dx::World world_;
  pt::BodyTable<dx::PointingHistory> bodies_{kMaxBodies};
  std::optional<Pending> pending_;
  beckon::Timer timeout_;
  beckon::Publisher<beckon_msg_Intent> command_;
  beckon::Publisher<geometry_msgs_msg_dds__PoseStamped_> goal_;
  beckon::Publisher<std_msgs_msg_dds__String_> say_;
  beckon::Publisher<beckon_msg_Clarification> dialogue_;
};

BECKON_PLUGIN(FusionGrounding)
