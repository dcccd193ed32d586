#include "beckon/skeleton/msr_action3d.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace beckon::skeleton {

std::string msr_action_name(int action) {
  static const char* const names[] = {
      "high_arm_wave", "horizontal_arm_wave", "hammer",   "hand_catch",   "forward_punch",
      "high_throw",    "draw_x",              "draw_tick", "draw_circle", "hand_clap",
      "two_hand_wave", "side_boxing",         "bend",     "forward_kick", "side_kick",
      "jogging",       "tennis_swing",        "tennis_serve", "golf_swing", "pick_up_and_throw"};
  if (action >= 1 && action <= 20) return names[action - 1];
  char text[16];
  std::snprintf(text, sizeof text, "a%02d", action);
  return text;
}

std::optional<MsrClip> parse_msr_name(const std::filesystem::path& file) {
  MsrClip clip;
  char tail[32] = {};
  if (std::sscanf(file.filename().c_str(), "a%2d_s%2d_e%2d_%31s", &clip.action, &clip.subject, &clip.instance, tail) != 4 ||
      std::string(tail) != "skeleton3D.txt")
    return std::nullopt;
  return clip;
}

MsrClip read_msr_clip(const std::filesystem::path& file) {
  std::optional<MsrClip> clip = parse_msr_name(file);
  if (!clip) throw SkeletonFileError(file.string() + ": not an MSR Action3D name (aAA_sSS_eEE_skeleton3D.txt)");
  std::ifstream in(file);
  if (!in) throw SkeletonFileError(file.string() + ": cannot read");
  std::string line;
  SkeletonFrame frame{};
  int joint = 0, number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream fields(line);
    float kx = 0, ky = 0, kz = 0, confidence = 0;  // Kinect skeleton space: x left, y up, z ahead
    if (!(fields >> kx >> ky >> kz >> confidence))
      throw SkeletonFileError(file.string() + ":" + std::to_string(number) + ": expected 'x y z confidence'");
    if (!std::isfinite(kx) || !std::isfinite(ky) || !std::isfinite(kz) || !std::isfinite(confidence))
      throw SkeletonFileError(file.string() + ":" + std::to_string(number) + ": non-finite value");
    frame[static_cast<std::size_t>(joint++)] = JointSample{kz, kx, ky, confidence};
    if (joint == joint_count) {
      clip->frames.push_back(frame);
      joint = 0;
    }
  }
  if (joint != 0)
    throw SkeletonFileError(file.string() + ": truncated: the last frame has " + std::to_string(joint) + " of 20 joints");
  if (clip->frames.empty()) throw SkeletonFileError(file.string() + ": no frames");
  return *clip;
}

std::vector<MsrClip> read_msr_folder(const std::filesystem::path& folder) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(folder))
    if (entry.is_regular_file() && parse_msr_name(entry.path())) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  std::vector<MsrClip> clips;
  for (const auto& f : files) clips.push_back(read_msr_clip(f));
  return clips;
}

}  // namespace beckon::skeleton
