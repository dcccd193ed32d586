// skeleton.file: replays skeleton clips (MSR Action3D text files, or Skeleton samples in a beckon
// recording) as beckon::msg::Skeleton frames, paced by the host clock, once or looped; with a
// folder or a labels file each clip carries its label, so recognition can be scored.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>

#include "beckon/plugin.hpp"
#include "beckon/recording/recording.hpp"
#include "beckon/skeleton/msr_action3d.hpp"
#include "beckon/skeleton/bridge.hpp"

namespace {

namespace fs = std::filesystem;
using namespace beckon::skeleton;

struct Clip {
  fs::path file;
  std::string label;  // empty when unknown
};

// The clip a recorded frame says it belongs to (empty clip_id: between clips).
struct ClipMark {
  std::string clip_id, label;
  bool end_of_clip = false;
};

struct TimedFrame {
  SkeletonFrame frame;
  std::int64_t offset_ns;        // from the clip's first frame
  std::optional<ClipMark> mark;  // recordings that mark their clips
};

bool is_recording(const fs::path& p) { return p.extension() == ".jsonl" || p.extension() == ".json"; }
bool is_labels(const fs::path& p) { return p.extension() == ".tsv"; }

class SkeletonFile : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "skeleton.file",
        .kind = beckon::Kind::sensor,
        .version = "1.0.0",
        .description =
            "Replays skeleton clips as Skeleton frames: MSR Action3D files "
            "(aAA_sSS_eEE_skeleton3D.txt) "
            "or beckon recordings (.jsonl); one clip, a folder, or a labels file (.tsv).",
        .license = "Apache-2.0",
        .params = {Param::path("input", "",
                               "a clip, a folder of clips (sorted by name), or a labels file "
                               "(.tsv: relative/path<TAB>label); empty = use 'files'"),
                   Param::list("files", beckon::Json::array(),
                               "clips to play in order, when 'input' is empty"),
                   Param::real(
                       "fps", 15.0,
                       "frame rate of MSR Action3D files (recordings keep their own timing)")
                       .range(1, 200)
                       .unit("Hz"),
                   Param::boolean("realtime", true,
                                  "pace frames on the host clock (false: back to back)"),
                   Param::real("gap", 1.0,
                               "pause between clips; the last frame is held (sent on) meanwhile")
                       .range(0, 60)
                       .unit("s"),
                   Param::boolean("loop", false,
                                  "start again after the last clip (input never finishes)"),
                   Param::boolean("label_from_name", true,
                                  "MSR files: label = the action's name (high_arm_wave, ...)"),
                   Param::string("body_id", "body1", "ROS4HRI body id of the replayed person"),
                   Param::string("frame_id", "kinect", "header.frame_id of the frames")},
        .topics = {beckon::writes<beckon_msg_Skeleton>(
            "skeleton", "humans/bodies/skeleton", beckon::Qos::sensor,
            "one frame per sample; end_of_clip on each clip's last")}};
  }

  void on_configure() override {
    out_ = publisher<beckon_msg_Skeleton>("skeleton");
    fps_ = param<double>("fps");
    realtime_ = param<bool>("realtime");
    gap_s_ = param<double>("gap");
    loop_ = param<bool>("loop");
    label_from_name_ = param<bool>("label_from_name");
    body_id_ = param<std::string>("body_id");
    frame_id_ = param<std::string>("frame_id");
    clips_ = playlist();
    // Every clip is read once now, so a broken one is named at configure (and left out).
    std::vector<Clip> good;
    std::string failures;
    for (const Clip& c : clips_) {
      try {
        load(c);
        good.push_back(c);
      } catch (const std::exception& e) {
        log_error(e.what(), " (skipped)");
        failures += std::string(failures.empty() ? "" : "; ") + e.what();
      }
    }
    if (!clips_.empty() && good.empty()) throw std::runtime_error("no playable clip: " + failures);
    clips_ = std::move(good);
    if (clips_.empty()) log_warn("no input and no files: nothing to play");
    next_clip_ = 0;
    frame_index_ = 0;
    next_ = after(beckon::nanoseconds(0), [this] { start_clip(); });
  }

  void on_cleanup() override {
    clips_.clear();
    frames_.clear();
  }

 private:
  std::vector<Clip> playlist() const {
    const std::string input = param<std::string>("input");
    const auto files = param<std::vector<std::string>>("files");
    if (!input.empty() && !files.empty()) throw std::runtime_error("give either 'input' or 'files', not both");
    std::vector<Clip> clips;
    const auto labelled = [&](const fs::path& p, std::string label = {}) {
      if (label.empty() && label_from_name_)
        if (const auto m = parse_msr_name(p)) label = msr_action_name(m->action);
      return Clip{p, label};
    };
    if (!input.empty()) {
      const fs::path path(input);
      std::error_code ec;
      if (fs::is_directory(path, ec)) {
        std::vector<fs::path> found;
        for (const auto& e : fs::directory_iterator(path))
          if (e.is_regular_file() && (parse_msr_name(e.path()) || is_recording(e.path()))) found.push_back(e.path());
        std::sort(found.begin(), found.end());
        for (const fs::path& f : found) clips.push_back(labelled(f));
        if (clips.empty()) throw std::runtime_error("'" + input + "' holds no MSR Action3D clip and no recording");
      } else if (is_labels(path)) {
        std::ifstream in(path);
        if (!in) throw std::runtime_error(input + ": cannot read the labels file");
        std::string line;
        int number = 0;
        while (std::getline(in, line)) {
          ++number;
          if (!line.empty() && line.back() == '\r') line.pop_back();
          if (line.empty() || line[0] == '#') continue;
          const auto tab = line.find('\t');
          const std::string file = line.substr(0, tab);
          const std::string label = tab == std::string::npos ? "" : line.substr(tab + 1);
          clips.push_back(labelled(path.parent_path() / file, label));
        }
        if (clips.empty()) throw std::runtime_error(input + ": lists no clips");
      } else {
        clips.push_back(labelled(path));
      }
    }
    for (const std::string& f : files) clips.push_back(labelled(f));
    return clips;
  }

  // The frames of a clip with their times; throws naming the file and line.
  std::vector<TimedFrame> load(const Clip& clip) const {
    std::vector<TimedFrame> out;
    if (is_recording(clip.file)) {
      const auto recorded = recorded_skeleton_samples(clip.file);
      // A recording that marks its own clips (a scenario, a replayed set) keeps them; otherwise
      // the whole recording is one clip, as an MSR file is.
      const bool marked = std::any_of(recorded.begin(), recorded.end(), [](const auto& r) { return !r.clip_id.empty(); });
      for (const RecordedSkeleton& r : recorded)
        out.push_back({r.frame, r.t_ns - recorded.front().t_ns,
                       marked ? std::optional<ClipMark>(ClipMark{r.clip_id, r.label, r.end_of_clip}) : std::nullopt});
    } else {
      const MsrClip msr = read_msr_clip(clip.file);
      const double period_ns = 1e9 / fps_;
      for (std::size_t i = 0; i < msr.frames.size(); ++i)
        out.push_back({msr.frames[i], static_cast<std::int64_t>(static_cast<double>(i) * period_ns), std::nullopt});
    }
    return out;
  }

  void start_clip() {
    while (true) {
      if (next_clip_ >= clips_.size()) {
        if (!loop_ || clips_.empty()) {
          if (!clips_.empty()) log_info("played ", clips_.size(), " clip(s)");
          input_finished();
          return;
        }
        next_clip_ = 0;
      }
      current_ = clips_[next_clip_++];
      try {
        frames_ = load(current_);
        break;
      } catch (const std::exception& e) {  // changed since configure
        log_error(e.what(), " (skipped)");
      }
    }
    next_frame_ = 0;
    clip_start_ns_ = now_ns();
    send_frame();
  }

  void send_frame() {
    const TimedFrame& f = frames_[next_frame_];
    const bool last = next_frame_ + 1 == frames_.size();
    if (f.mark) publish(f.frame, f.mark->clip_id, f.mark->label, f.mark->end_of_clip);
    else publish(f.frame, current_.file.string(), current_.label, last);
    ++next_frame_;
    if (!last) {
      std::int64_t delay = 0;
      if (realtime_) delay = std::max<std::int64_t>(0, clip_start_ns_ + frames_[next_frame_].offset_ns - now_ns());
      next_ = after(beckon::nanoseconds(delay), [this] { send_frame(); });
      return;
    }
    // Between clips the person stays in view: the last frame is held, outside any clip.
    hold_until_ns_ = now_ns() + beckon::to_nanoseconds(gap_s_).count();
    hold_frame_ = f.frame;
    hold();
  }

  void hold() {
    const std::int64_t period = static_cast<std::int64_t>(1e9 / fps_);
    if (gap_s_ <= 0 || now_ns() + period > hold_until_ns_) {
      next_ = after(beckon::nanoseconds(std::max<std::int64_t>(0, hold_until_ns_ - now_ns())), [this] { start_clip(); });
      return;
    }
    next_ = after(beckon::nanoseconds(period), [this] {
      publish(hold_frame_, "", "", false);
      hold();
    });
  }

  void publish(const SkeletonFrame& frame, const std::string& clip_id, const std::string& label, bool last) {
    beckon::Sample<beckon_msg_Skeleton> msg;
    beckon::set_stamp(msg->header, now_ns(), frame_id_);
    beckon::assign(msg->body_id, body_id_);
    fill_joints(*msg, frame);
    msg->frame_index = frame_index_++;
    beckon::assign(msg->source, name());
    beckon::assign(msg->clip_id, clip_id);
    beckon::assign(msg->label, label);
    msg->end_of_clip = last;
    out_.publish(*msg);
  }

  beckon::Publisher<beckon_msg_Skeleton> out_;
  double fps_ = 15, gap_s_ = 1;
  bool realtime_ = true, loop_ = false, label_from_name_ = true;
  std::string body_id_, frame_id_;
  std::vector<Clip> clips_;
  std::size_t next_clip_ = 0;
  Clip current_;
  std::vector<TimedFrame> frames_;
  std::size_t next_frame_ = 0;
  std::int64_t clip_start_ns_ = 0, hold_until_ns_ = 0;
  SkeletonFrame hold_frame_{};
  std::uint64_t frame_index_ = 0;
  beckon::Timer next_;  // the next frame or clip, when it is due
};

}  // namespace

BECKON_PLUGIN(SkeletonFile)
