// beckon-handpose (`beckon handpose synth|import|train|info|inspect`): labelled hand clouds and
// the databases gesture.handpose classifies with (seed 004). `beckon eval handpose` scores a
// database.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <sstream>

#include "beckon/cli/cli.hpp"
#include "beckon/cloud/pointcloud2.hpp"
#include "beckon/handpose/training.hpp"
#include "beckon/msgs.hpp"
#include "beckon/pointing/body.hpp"
#include "beckon/recording/recording.hpp"
#include "beckon/text/format.hpp"
#include "beckon/handsynth/handsynth.hpp"

namespace beckon {
namespace {

namespace fs = std::filesystem;
using handpose::Dataset;
using handpose::LabelledCloud;


pointing::Zone zone_of(const handsynth::Frame& f) {
  if (f.hand_joint.z > f.neck.z) return pointing::Zone::above_neck;
  if (f.hand_joint.z < f.hip_center.z) return pointing::Zone::below_hips;
  return pointing::Zone::neck_to_hips;
}

struct SynthOptions {
  int people = 4;
  std::uint64_t seed = 1;
  int frames = 25;  // per person, pose and hand
  std::string poses = "closed,one,victory,three,five,thumbs_up,pointing";
  std::string hands = "right";
  std::string output;
};

int run_synth(const SynthOptions& o) {
  std::vector<handsynth::Pose> poses;
  for (const std::string& name : text::split(o.poses, ',')) {
    const auto pose = handsynth::parse_pose(name);
    if (!pose)
      throw std::invalid_argument("--poses: unknown pose '" + name +
                                  "' (closed, one, victory, three, five, thumbs_up, pointing)");
    poses.push_back(*pose);
  }
  std::vector<pointing::Side> hands;
  for (const std::string& name : text::split(o.hands, ',')) {
    const auto side = pointing::parse_side(name);
    if (!side) throw std::invalid_argument("--hands: '" + name + "' is not left or right");
    hands.push_back(*side);
  }
  if (poses.empty() || hands.empty())
    throw std::invalid_argument("--poses and --hands must name at least one each");
  Dataset data{o.output, {}};
  const int total = o.people * static_cast<int>(poses.size() * hands.size()) * o.frames;
  int done = 0;
  for (int p = 0; p < o.people; ++p) {
    // A person is a function of (seed, index): another --seed is other people.
    const std::uint64_t person_seed = o.seed * 1000003ULL + static_cast<std::uint64_t>(p);
    const handsynth::Person person = handsynth::random_person(person_seed);
    const std::string name = "s" + std::to_string(o.seed) + "p" + std::to_string(p);
    std::mt19937_64 rng(person_seed ^ 0x9e3779b97f4a7c15ULL);
    for (const handsynth::Pose pose : poses)
      for (const pointing::Side hand : hands)
        for (int k = 0; k < o.frames; ++k) {
          const handsynth::Frame frame =
              handsynth::render(handsynth::random_scene(person, pose, hand, rng), rng);
          char file[160];
          std::snprintf(file, sizeof file, "%s/%s-%s-%03d.pcd", name.c_str(),
                        handsynth::to_string(pose), pointing::to_string(hand), k);
          handpose::save_pcd(fs::path(o.output) / file, frame.cloud);
          data.clouds.push_back({file, handsynth::to_string(pose), hand, name, frame.hand_joint,
                                 zone_of(frame), frame.wrist, frame.elbow});
          if (++done % 100 == 0)
            std::fprintf(stderr, "beckon handpose synth: %d / %d clouds\n", done, total);
        }
  }
  data.save_index();
  std::printf("%zu clouds of %d people (%zu poses, %zu hands) in %s\n", data.clouds.size(),
              o.people, poses.size(), hands.size(), o.output.c_str());
  return 0;
}

// --- import: a user's own captures -------------------------------------------------------

struct ImportOptions {
  std::string recording, output, label, hand = "right", person = "me", body;
  double from_s = 0, to_s = 1e18, max_skew_s = 0.05, min_confidence = 0.5;
};

// One body's frame of a recording, as gesture.handpose sees it.
struct RecordedBody {
  std::int64_t t_ns = 0;
  pointing::Body body;
};

// Clouds of a `beckon record` recording (PointCloud2 and Skeleton samples) as labelled dataset
// entries: each cloud within [from, to] (seconds from the recording's first sample) with the
// body's skeleton nearest in time (within max_skew), the hand joint, wrist and elbow as
// gesture.handpose takes them. Appends to DIR when it already holds a dataset.
int run_import(const ImportOptions& o) {
  const auto side = pointing::parse_side(o.hand);
  if (!side) throw std::invalid_argument("--hand: '" + o.hand + "' is not left or right");
  if (o.label.empty()) throw std::invalid_argument("--label: the pose these clouds show");
  const fs::path file(o.recording);
  const auto fail = [&](const recording::Sample& s, const std::string& what) {
    return std::invalid_argument(file.string() + ":" + std::to_string(s.line) + ": " + what);
  };
  // First pass: the skeletons (small), and the recording's start.
  std::vector<RecordedBody> bodies;
  std::optional<std::int64_t> start_ns;
  {
    recording::Reader reader(file);
    while (const auto s = reader.next()) {
      if (!start_ns) start_ns = s->t_ns;
      if (s->type != MsgTraits<beckon_msg_Skeleton>::name) continue;
      Sample<beckon_msg_Skeleton> msg;
      try {
        type_support_of<beckon_msg_Skeleton>().from_json(s->data, msg.get());
      } catch (const JsonError& e) {
        throw fail(*s, e.what());
      }
      if (!o.body.empty() && str(msg->body_id) != o.body) continue;
      bodies.push_back({s->t_ns, pointing::body_of(*msg)});
    }
  }
  if (bodies.empty())
    throw std::invalid_argument(file.string() + ": no Skeleton samples" +
                                (o.body.empty() ? std::string() : " of body '" + o.body + "'") +
                                ": the hand joint places the crop");
  const fs::path folder(o.output);
  Dataset data{folder, {}};
  if (fs::exists(folder / "index.tsv")) data = Dataset::load(folder);
  std::set<std::string> taken;
  for (const LabelledCloud& c : data.clouds) taken.insert(c.file);
  const auto skew_ns = static_cast<std::int64_t>(o.max_skew_s * 1e9);
  int imported = 0, unpaired = 0, no_hand = 0, index = 0;
  recording::Reader reader(file);
  while (const auto s = reader.next()) {
    if (s->type != MsgTraits<sensor_msgs_msg_dds__PointCloud2_>::name) continue;
    const double at_s = static_cast<double>(s->t_ns - *start_ns) * 1e-9;
    if (at_s < o.from_s || at_s > o.to_s) continue;
    Sample<sensor_msgs_msg_dds__PointCloud2_> msg;
    geometry::OrganisedCloud cloud;
    try {
      type_support_of<sensor_msgs_msg_dds__PointCloud2_>().from_json(s->data, msg.get());
      cloud = cloud::from_pointcloud2(*msg);
    } catch (const std::exception& e) {
      throw fail(*s, std::string("a cloud that cannot be read: ") + e.what());
    }
    const std::int64_t stamp = stamp_ns(msg->header_);
    const RecordedBody* best = nullptr;
    for (const RecordedBody& b : bodies)
      if (std::llabs(b.body.time_ns - stamp) <= skew_ns &&
          (!best || std::llabs(b.body.time_ns - stamp) < std::llabs(best->body.time_ns - stamp)))
        best = &b;
    if (!best) {
      ++unpaired;
      continue;
    }
    const pointing::Arm& arm = *side == pointing::Side::left ? best->body.left : best->body.right;
    const pointing::Joint& joint = arm.hand.usable(o.min_confidence) ? arm.hand : arm.wrist;
    if (!joint.usable(o.min_confidence)) {
      ++no_hand;
      continue;
    }
    const auto point = [](const pointing::Joint& j) {
      return geometry::Point3f{static_cast<float>(j.x), static_cast<float>(j.y), static_cast<float>(j.z)};
    };
    LabelledCloud entry{"", o.label, *side, o.person, point(joint),
                        pointing::hand_zone(joint, best->body, o.min_confidence), std::nullopt, std::nullopt};
    if (&joint != &arm.wrist && arm.wrist.usable(o.min_confidence) && arm.elbow.usable(o.min_confidence)) {
      entry.wrist = point(arm.wrist);
      entry.elbow = point(arm.elbow);
    }
    do {
      char name[200];
      std::snprintf(name, sizeof name, "%s/%s-%s-%04d.pcd", o.person.c_str(), o.label.c_str(),
                    pointing::to_string(*side), index++);
      entry.file = name;
    } while (!taken.insert(entry.file).second);
    handpose::save_pcd(folder / entry.file, cloud);
    data.clouds.push_back(std::move(entry));
    ++imported;
  }
  if (imported == 0)
    throw std::invalid_argument(file.string() + ": no cloud between " + std::to_string(o.from_s) + " and " +
                                std::to_string(std::min(o.to_s, 1e9)) + " s had a skeleton within " +
                                std::to_string(o.max_skew_s) + " s with the " + o.hand + " hand tracked (" +
                                std::to_string(unpaired) + " without a skeleton, " + std::to_string(no_hand) +
                                " without the hand)");
  data.save_index();
  std::printf("%d clouds of '%s' (%s hand, %s) into %s: %zu in the dataset; skipped %d without a skeleton "
              "within %.3f s, %d without the hand\n",
              imported, o.label.c_str(), o.hand.c_str(), o.person.c_str(), o.output.c_str(),
              data.clouds.size(), unpaired, o.max_skew_s, no_hand);
  return 0;
}

struct TrainCliOptions {
  std::string input, output, poses, hand, distance = "chi_square", descriptor = "esf";
  bool no_wrist_cut = false;
  handpose::TrainOptions train;
};

handpose::Selection selection_of(const std::string& poses, const std::string& hand) {
  handpose::Selection s;
  s.labels = text::split(poses, ',');
  if (!hand.empty()) {
    s.hand = pointing::parse_side(hand);
    if (!s.hand) throw std::invalid_argument("--hand: '" + hand + "' is not left or right");
  }
  return s;
}

int run_train(TrainCliOptions o) {
  const auto distance = handpose::parse_distance(o.distance);
  if (!distance) throw std::invalid_argument("--distance: l1 or chi_square");
  o.train.distance = *distance;
  o.train.extraction.descriptor = *handpose::parse_descriptor(o.descriptor);
  o.train.extraction.wrist_cut = !o.no_wrist_cut;
  const Dataset data = Dataset::load(o.input);
  std::vector<std::string> skipped;
  const handpose::Database db =
      handpose::train(data, selection_of(o.poses, o.hand), o.train, &skipped);
  for (const std::string& s : skipped) std::cerr << "beckon handpose train: skipped " << s << "\n";
  db.save(o.output);
  std::printf(
      "%zu models of %zu poses (%zu clouds skipped: no hand), rejection beyond %.3g, in %s\n",
      db.models.size(), db.labels().size(), skipped.size(), db.reject_distance, o.output.c_str());
  return 0;
}

int run_info(const std::string& file) {
  const handpose::Database db = handpose::Database::load(file);
  std::printf(
      "%s: %zu models, %s descriptor, %s distance, %s, voxel %.3f m, rejection beyond %.3g\n",
      file.c_str(), db.models.size(), handpose::to_string(db.extraction.descriptor),
      handpose::to_string(db.distance),
      db.extraction.wrist_cut ? "cut at the wrist" : "forearm kept", db.extraction.voxel_m,
      db.reject_distance);
  std::map<std::string, int> count;
  std::set<std::string> people;
  for (const auto& m : db.models) ++count[m.label], people.insert(m.person);
  for (const auto& [label, n] : count) std::printf("  %-12s %d\n", label.c_str(), n);
  std::printf("  people: %zu\n", people.size());
  return 0;
}

// What the extraction finds in each cloud: a look before training.
int run_inspect(const std::string& folder, int limit, const handpose::ExtractionOptions& options) {
  const Dataset data = Dataset::load(folder);
  int shown = 0;
  for (const LabelledCloud& c : data.clouds) {
    if (limit > 0 && shown++ >= limit) break;
    const auto cloud = handpose::load_pcd(data.path_of(c));
    const auto t0 = std::chrono::steady_clock::now();
    const auto hand = handpose::extract_hand(cloud, c.arm(), options);
    const auto t1 = std::chrono::steady_clock::now();
    double vfh_ms = 0;
    if (hand.found()) {
      (void)handpose::describe(hand.points, options);
      vfh_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
    }
    std::printf(
        "%-32s %-10s depth %.2f m: %6zu cropped, %zu clusters, hand %6zu points; extract %.1f ms, "
        "vfh %.1f ms%s%s\n",
        c.file.c_str(), c.label.c_str(), c.joint.x, hand.cropped, hand.clusters, hand.points.size(),
        std::chrono::duration<double, std::milli>(t1 - t0).count(), vfh_ms,
        hand.found() ? "" : "  no hand: ", hand.reason.c_str());
  }
  return 0;
}

template <class F>
int guarded(const char* verb, F&& f) {
  try {
    return f();
  } catch (const std::exception& e) {
    std::cerr << "beckon handpose " << verb << ": " << e.what() << "\n";
    return cli::kBadInput;
  }
}

}  // namespace
}  // namespace beckon

int main(int argc, char** argv) {
  using namespace beckon;
  cli::Command app("beckon handpose", "(synth | import | train | info | inspect) [options]",
                   "Labelled hand clouds and hand-pose databases for gesture.handpose (seed 004).\n"
                   "Exit codes: 0 done, 2 bad input.");
  app.require_subcommand(1);

  SynthOptions synth;
  CLI::App* synth_cmd = cli::subcommand(
      app, "synth", "--people N --seed S [--poses LIST] [--hands LIST] [--frames K] -o DIR",
      "Renders synthetic people's hands as a Kinect v1 sees them (640x480 organised clouds, its "
      "depth\n"
      "quantisation and noise, missing pixels at silhouettes) into DIR/index.tsv and PCD files.\n"
      "Another --seed gives other people: train on one seed, test on another.");
  synth_cmd->add_option("--people", synth.people, "how many people")->check(CLI::Range(1, 10000));
  synth_cmd->add_option("--seed", synth.seed, "who they are");
  synth_cmd->add_option("--poses", synth.poses, "comma-separated poses");
  synth_cmd->add_option("--hands", synth.hands, "comma-separated: left, right");
  synth_cmd->add_option("--frames", synth.frames, "captures per person, pose and hand")
      ->check(CLI::Range(1, 100000));
  synth_cmd->add_option("-o,--output", synth.output, "dataset folder")
      ->required()
      ->type_name("DIR");

  ImportOptions import;
  CLI::App* import_cmd = cli::subcommand(
      app, "import", "RECORDING -o DIR --label POSE [--hand SIDE] [--person NAME] [--from S] [--to S]",
      "Adds the clouds of a `beckon record` recording (a Kinect's PointCloud2 and Skeleton topics) to\n"
      "the dataset DIR as captures of one pose: each cloud with the skeleton nearest in time, the\n"
      "hand joint, wrist and elbow taken as gesture.handpose takes them. Record each pose, import\n"
      "each with its label (--from/--to keep the seconds you held it), then `beckon handpose train DIR`.");
  import_cmd->add_option("recording", import.recording, "a beckon recording (JSON lines)")->required();
  import_cmd->add_option("-o,--output", import.output, "dataset folder (appended to)")
      ->required()
      ->type_name("DIR");
  import_cmd->add_option("--label", import.label, "the pose shown (closed, one, victory, five, ...)")
      ->required();
  import_cmd->add_option("--hand", import.hand, "the hand that shows it: left or right");
  import_cmd->add_option("--person", import.person, "who: names the files and the person column");
  import_cmd->add_option("--body", import.body, "only this body id (default: any)");
  import_cmd->add_option("--from", import.from_s, "seconds from the recording's start")->check(cli::at_least(0));
  import_cmd->add_option("--to", import.to_s, "seconds from the recording's start")->check(cli::at_least(0));
  import_cmd->add_option("--max-skew", import.max_skew_s, "cloud to skeleton, s")->check(cli::at_least(0));

  TrainCliOptions train;
  CLI::App* train_cmd = cli::subcommand(
      app, "train", "DIR -o DB.json [--poses LIST] [--hand SIDE] [options]",
      "Builds a database from a dataset folder (synthetic or real captures: DIR/index.tsv): crops "
      "each\n"
      "hand, clusters, describes it by its VFH and keeps the descriptors with their labels.");
  train_cmd->add_option("input", train.input, "dataset folder")->required()->type_name("DIR");
  train_cmd->add_option("-o,--output", train.output, "database file")
      ->required()
      ->type_name("DB.json");
  train_cmd->add_option("--poses", train.poses, "only these poses (comma-separated)");
  train_cmd->add_option("--hand", train.hand, "only this hand: left or right");
  train_cmd->add_option("--distance", train.distance, "l1 or chi_square")
      ->check(CLI::IsMember({"l1", "chi_square"}));
  train_cmd
      ->add_option("--descriptor", train.descriptor, "esf (beckon's default) or vfh (seed 004)")
      ->check(CLI::IsMember({"esf", "vfh"}));
  train_cmd->add_flag("--no-wrist-cut", train.no_wrist_cut,
                      "keep the forearm in the hand's cluster (seed 004)");
  auto& ex = train.train.extraction;
  ex.voxel_m = 0.005;
  train_cmd->add_option("--crop-radius", ex.crop_radius_m, "m around the hand joint")
      ->check(cli::at_least(0.01));
  train_cmd->add_option("--cluster-tolerance", ex.cluster_tolerance_m, "m")
      ->check(cli::at_least(0.001));
  train_cmd->add_option("--depth-scale", ex.depth_scale,
                  "the hand's depth about its centroid, scaled before describing (1 = as seen)")
      ->check(CLI::Range(0.0, 1.0));
  train_cmd->add_option("--voxel", ex.voxel_m, "voxel grid leaf, m (0 = none)")
      ->check(cli::at_least(0));
  train_cmd
      ->add_option("--outlier-neighbours", ex.outlier_neighbours,
                   "statistical outlier removal (0 = none)")
      ->check(CLI::Range(0, 1000));
  train_cmd->add_option("--normal-radius", ex.normal_radius_m, "m")->check(cli::at_least(0.002));
  train_cmd
      ->add_option("--reject-factor", train.train.reject_factor,
                   "rejection threshold factor (0 = never reject)")
      ->check(cli::at_least(0));

  std::string info_file;
  CLI::App* info_cmd = cli::subcommand(app, "info", "DB.json", "What a database holds.");
  info_cmd->add_option("database", info_file, "database file")->required();

  std::string inspect_folder;
  int inspect_limit = 20;
  handpose::ExtractionOptions inspect_options;
  inspect_options.voxel_m = 0.005;
  inspect_options.wrist_cut = true;
  inspect_options.descriptor = handpose::DescriptorKind::esf;
  CLI::App* inspect_cmd = cli::subcommand(
      app, "inspect", "DIR [--limit N]",
      "What the extraction finds in each cloud of a dataset (points, clusters, time).");
  inspect_cmd->add_option("folder", inspect_folder, "dataset folder")->required();
  inspect_cmd->add_option("--limit", inspect_limit, "clouds to show (0 = all)")
      ->check(CLI::Range(0, 1000000));
  inspect_cmd->add_option("--voxel", inspect_options.voxel_m, "voxel grid leaf, m (0 = none)")
      ->check(cli::at_least(0));
  inspect_cmd->add_option("--normal-radius", inspect_options.normal_radius_m, "m")
      ->check(cli::at_least(0.002));

  if (const auto done = cli::parse(app, argc, argv)) return *done;
  if (inspect_cmd->parsed())
    return guarded("inspect",
                   [&] { return run_inspect(inspect_folder, inspect_limit, inspect_options); });
  if (synth_cmd->parsed()) return guarded("synth", [&] { return run_synth(synth); });
  if (import_cmd->parsed()) return guarded("import", [&] { return run_import(import); });
  if (train_cmd->parsed()) return guarded("train", [&] { return run_train(train); });
  if (info_cmd->parsed()) return guarded("info", [&] { return run_info(info_file); });
  return cli::kBadInput;
}
