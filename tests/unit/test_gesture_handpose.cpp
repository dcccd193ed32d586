// gesture.handpose on the bus: a synthetic Kinect frame and its skeleton in, one HandPose per
// hand out (label, zone, points); bad clouds are rejected at the port, a cloud without the hand
// is a rejected pose with its reason, and nothing crashes.
#include <gtest/gtest.h>

#include <random>

#include "beckon/cloud/pointcloud2.hpp"
#include "beckon/handpose/training.hpp"
#include "beckon/handsynth/handsynth.hpp"
#include "beckon/skeleton/joints.hpp"
#include "plugin_test.hpp"

namespace beckon::test {
namespace {

namespace hs = beckon::handsynth;

struct SeenPose {
  std::string body_id, hand, label, zone, reason;
  bool rejected;
  std::uint32_t points;
};

class GestureHandposePlugin : public PluginTest {
 protected:
  void SetUp() override {
    load_bundled("gesture_handpose");
    // A small database of two people's five and closed right hands, trained here.
    std::mt19937_64 rng(11);
    handpose::Database db;
    db.extraction.voxel_m = 0.005;
    db.extraction.wrist_cut = true;
    db.extraction.descriptor = handpose::DescriptorKind::esf;
    for (int p = 0; p < 2; ++p) {
      const hs::Person person = hs::random_person(100 + static_cast<std::uint64_t>(p));
      for (const hs::Pose pose : {hs::Pose::five, hs::Pose::closed})
        for (int k = 0; k < 4; ++k) {
          const hs::Frame f =
              hs::render(hs::random_scene(person, pose, pointing::Side::right, rng), rng);
          const auto hand =
              handpose::extract_hand(f.cloud, {f.hand_joint, f.wrist, f.elbow}, db.extraction);
          ASSERT_TRUE(hand.found()) << hand.reason;
          db.models.push_back({hs::to_string(pose), "p" + std::to_string(p),
                               handpose::describe(hand.points, db.extraction)});
        }
    }
    db_file_ = (dir_.path() / "db.json").string();
    db.save(db_file_);
  }

  std::unique_ptr<host::Runtime> make() {
    auto rt = runtime(
        instance(
            "hp", "gesture.handpose", "{database: " + db_file_ + ", hands: right}",
            {{"skeleton", skeleton_topic_}, {"cloud", cloud_topic_}, {"handpose", pose_topic_}}),
        "realtime", lossless({skeleton_topic_, cloud_topic_, pose_topic_}));
    poses_ = lossless_reader<beckon_msg_HandPose>(*rt, pose_topic_, BECKON_QOS_SENSOR);
    return rt;
  }

  void send_skeleton(TestWriter<beckon_msg_Skeleton>& w, const hs::Frame& f, std::int64_t stamp,
                     const char* body = "7") {
    Sample<beckon_msg_Skeleton> s;
    set_stamp(s->header, stamp, "kinect");
    assign(s->body_id, body);
    const auto v = [](const geometry::Point3f& p) {
      return skeleton::JointValue{p.x, p.y, p.z, 1.0};
    };
    skeleton::assign_joints(*s,
                            {"right_hand", "right_wrist", "right_elbow", "right_shoulder", "neck",
                             "head", "hip_center"},
                            {v(f.hand_joint), v(f.wrist), v(f.elbow), v(f.shoulder), v(f.neck),
                             v(f.head), v(f.hip_center)});
    ASSERT_TRUE(w.write(*s));
  }

  bool wait_for(host::Runtime& rt, std::size_t n) {
    return spin_until(rt, [&] {
      poses_->take([&](const beckon_msg_HandPose& h) {
        seen_.push_back({std::string(str(h.body_id)), std::string(str(h.hand)),
                         std::string(str(h.label)), std::string(str(h.zone)),
                         std::string(str(h.reason)), h.rejected, h.points});
      });
      return seen_.size() >= n;
    });
  }

  std::string db_file_;
  const std::string skeleton_topic_ = unique_topic("skeleton");
  const std::string cloud_topic_ = unique_topic("cloud");
  const std::string pose_topic_ = unique_topic("handpose");
  std::unique_ptr<TestReader<beckon_msg_HandPose>> poses_;
  std::vector<SeenPose> seen_;
};

TEST_F(GestureHandposePlugin, AFrameAndItsSkeletonGiveTheHandsPoseAndZone) {
  auto rt = make();
  ASSERT_TRUE(rt->start()) << status_of(*rt, "hp").error;
  const host::QosPtr q = host::make_qos(BECKON_QOS_SENSOR);
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(5));
  TestWriter<beckon_msg_Skeleton> skeletons(rt->participant(), skeleton_topic_, q.get());
  TestWriter<sensor_msgs_msg_dds__PointCloud2_> clouds(rt->participant(), cloud_topic_, q.get());
  ASSERT_TRUE(skeletons.wait_for_readers(1));
  ASSERT_TRUE(clouds.wait_for_readers(1));

  std::mt19937_64 rng(5);
  const hs::Person someone = hs::random_person(900);  // not in the database
  const hs::Frame f =
      hs::render(hs::random_scene(someone, hs::Pose::five, pointing::Side::right, rng), rng);
  const std::int64_t stamp = 2'000'000'000;
  // The cloud first: it waits for the skeleton of its moment, which comes on another topic.
  ASSERT_TRUE(clouds.write(*cloud::to_pointcloud2(f.cloud, "kinect", stamp)));
  for (int i = 0; i < 20; ++i) rt->spin(0.002);
  EXPECT_TRUE(seen_.empty());
  send_skeleton(skeletons, f, stamp);
  ASSERT_TRUE(wait_for(*rt, 1)) << "no hand pose";
  EXPECT_EQ(seen_[0].body_id, "7");
  EXPECT_EQ(seen_[0].hand, "right");
  const char* zone = f.hand_joint.z > f.neck.z         ? "above_neck"
                     : f.hand_joint.z < f.hip_center.z ? "below_hips"
                                                       : "neck_to_hips";
  EXPECT_EQ(seen_[0].zone, zone);
  EXPECT_GT(seen_[0].points, 100u);
  EXPECT_FALSE(seen_[0].label.empty() && !seen_[0].rejected);

  // The same cloud with the hand erased (every point within 30 cm of it gone): a rejection
  // with a reason, not a crash and not a pose.
  geometry::OrganisedCloud without = f.cloud;
  for (auto& p : without.points)
    if (std::hypot(p.x - f.hand_joint.x, p.y - f.hand_joint.y, p.z - f.hand_joint.z) < 0.3f)
      p = {NAN, NAN, NAN};
  ASSERT_TRUE(clouds.write(*cloud::to_pointcloud2(without, "kinect", stamp + 1000)));
  send_skeleton(skeletons, f, stamp + 1000);
  ASSERT_TRUE(wait_for(*rt, 2));
  EXPECT_TRUE(seen_[1].rejected);
  EXPECT_NE(seen_[1].reason.find("points within 24 cm"), std::string::npos) << seen_[1].reason;

  // A malformed cloud (data shorter than its rows say) is rejected at the port; the next good
  // one is still classified.
  auto broken = cloud::to_pointcloud2(f.cloud, "kinect", stamp + 2000);
  broken->data_._length /= 2;
  ASSERT_TRUE(clouds.write(*broken));
  broken->data_._length *= 2;  // the sample frees its whole buffer
  ASSERT_TRUE(clouds.write(*cloud::to_pointcloud2(f.cloud, "kinect", stamp + 3000)));
  send_skeleton(skeletons, f, stamp + 3000);
  ASSERT_TRUE(wait_for(*rt, 3));
  EXPECT_GE(status_of(*rt, "hp").rejected, 1u);
  EXPECT_EQ(status_of(*rt, "hp").state, host::State::active);
  // A cloud far from body 7's last skeleton is not matched with it: no pose (another body's
  // skeleton at the cloud's time, with no arms, lets the cloud go on).
  ASSERT_TRUE(clouds.write(*cloud::to_pointcloud2(f.cloud, "kinect", stamp + 5'000'000'000)));
  {
    Sample<beckon_msg_Skeleton> other;
    set_stamp(other->header, stamp + 5'000'000'000, "kinect");
    assign(other->body_id, "8");
    ASSERT_TRUE(skeletons.write(*other));
  }
  for (int i = 0; i < 100; ++i) rt->spin(0.002);
  poses_->take([&](const beckon_msg_HandPose&) { seen_.push_back({}); });
  EXPECT_EQ(seen_.size(), 3u);
  rt->stop();
}

TEST_F(GestureHandposePlugin, AMissingOrBrokenDatabaseIsNamed) {
  db_file_ = (dir_.path() / "none.json").string();
  auto rt = make();
  const std::string error = start_error(*rt);
  EXPECT_NE(error.find("none.json"), std::string::npos) << error;
}

}  // namespace
}  // namespace beckon::test
