// Labelled hand clouds on disk, for `beckon handpose train|eval` and `beckon handpose synth`:
//
//   DIR/index.tsv    file label hand person joint_x joint_y joint_z zone [wrist_x wrist_y wrist_z
//                    elbow_x elbow_y elbow_z]   (tab-separated, a header line first)
//   DIR/<file>.pcd   the whole frame as the sensor saw it (PCD, organised, x y z in metres)
//
// joint_* is the skeleton's hand joint in the cloud's frame (REP 103), wrist_* and elbow_* its
// wrist and elbow (optional: without them the wrist cut is not made), zone one of
// lib/pointing's zone names. Real captures go through the same layout: a user with a Kinect
// records clouds and skeletons and writes the same index (docs:
// plugins/recognizers/gesture_handpose).
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "beckon/geometry/cloud.hpp"
#include "beckon/handpose/extract.hpp"
#include "beckon/pointing/pointing.hpp"

namespace beckon::handpose {

struct LabelledCloud {
  std::string file;  // relative to the dataset folder
  std::string label;
  pointing::Side hand = pointing::Side::right;
  std::string person;
  geometry::Point3f joint;
  pointing::Zone zone = pointing::Zone::unknown;
  std::optional<geometry::Point3f> wrist, elbow;
  ArmJoints arm() const { return {joint, wrist, elbow}; }
};

class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Dataset {
  std::filesystem::path folder;
  std::vector<LabelledCloud> clouds;

  // Reads DIR/index.tsv; DatasetError naming the file and line for anything malformed.
  static Dataset load(const std::filesystem::path& folder);
  void save_index() const;
  std::filesystem::path path_of(const LabelledCloud& c) const { return folder / c.file; }
};

// PCD files through PCL's reader and writer (binary, LZF-compressed when written).
geometry::OrganisedCloud load_pcd(const std::filesystem::path& file);
void save_pcd(const std::filesystem::path& file, const geometry::OrganisedCloud& cloud);

}  // namespace beckon::handpose
