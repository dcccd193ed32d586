// MSR Action3D skeleton files (aAA_sSS_eEE_skeleton3D.txt): 20 Kinect v1 joints per frame, one
// "x y z confidence" line each. Joint order as in the dataset's drawskt.m bone list.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace beckon::skeleton {

class SkeletonFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum MsrJoint : int {
  left_shoulder = 0, right_shoulder, shoulder_center, spine, left_hip, right_hip, hip_center,
  left_elbow, right_elbow, left_wrist, right_wrist, left_hand, right_hand, left_knee, right_knee,
  left_ankle, right_ankle, left_foot, right_foot, head, joint_count
};

// Sensor frame of beckon::msg::Skeleton (REP 103): x ahead of the sensor, y to its left, z up,
// metres. The Kinect's skeleton space (x left, y up, z ahead) is turned into it on reading.
struct JointSample {
  float x = 0, y = 0, z = 0;
  float confidence = 0;
};

using SkeletonFrame = std::array<JointSample, joint_count>;

struct MsrClip {
  int action = 0, subject = 0, instance = 0;  // from the file name
  std::vector<SkeletonFrame> frames;
};

// The dataset's action names (Li, Zhang and Liu, CVPR workshops 2010), 1..20, in snake case:
// 1 high_arm_wave ... 20 pick_up_and_throw. "a07" style for numbers outside 1..20.
std::string msr_action_name(int action);

// Label parts of a file name, nullopt when it is not aAA_sSS_eEE_skeleton3D.txt.
std::optional<MsrClip> parse_msr_name(const std::filesystem::path& file);
// Reads a clip; throws SkeletonFileError naming the file and line for a truncated or malformed
// file (a count not a multiple of 20 joints, a non-number, a non-finite value).
MsrClip read_msr_clip(const std::filesystem::path& file);
// Every clip in a folder, sorted by name.
std::vector<MsrClip> read_msr_folder(const std::filesystem::path& folder);

}  // namespace beckon::skeleton
