// Seed 004's hand extraction (section 2.4) and descriptor (section 2.5): the points of a depth
// cloud within 24 cm of the skeleton's hand joint, Euclidean clusters of them (3 cm tolerance,
// 100 to 30000 points), the cluster nearest the joint, optionally thinned by a voxel grid and
// cleaned of outliers, described by PCL's Viewpoint Feature Histogram (308 bins).
//
// PCL stays inside lib/handpose's sources: callers see plain points (geometry::OrganisedCloud),
// so nothing that includes this header pays PCL's compile time.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "beckon/geometry/cloud.hpp"

namespace beckon::handpose {

inline constexpr std::size_t kVfhBins = 308;  // PCL's VFHSignature308
inline constexpr std::size_t kEsfBins = 640;  // PCL's ESFSignature640
// A global shape descriptor: a histogram of kVfhBins or kEsfBins bins.
using Descriptor = std::vector<float>;

enum class DescriptorKind {
  vfh,  // seed 004: Viewpoint Feature Histogram, from surface normals; depends on the view
  esf,  // Ensemble of Shape Functions (Wohlkinger & Vincze 2011): distances, angles and areas
        // of random point triples; no normals, and the same whatever way the hand is turned
};
const char* to_string(DescriptorKind kind);  // "vfh", "esf"
std::optional<DescriptorKind> parse_descriptor(std::string_view text);

// The skeleton's joints of one arm, in the cloud's frame. The hand joint centres the crop; with
// the wrist and elbow, the forearm can be cut off at the wrist (see ExtractionOptions).
struct ArmJoints {
  geometry::Point3f hand;
  std::optional<geometry::Point3f> wrist, elbow;
};

struct ExtractionOptions {
  double crop_radius_m = 0.24;        // seed 004: 14.2 cm joint error + half a 19.5 cm hand
  double cluster_tolerance_m = 0.03;  // seed 004: a point closer than 3 cm joins a cluster
  std::size_t min_cluster_points = 100;
  std::size_t max_cluster_points = 30000;
  double voxel_m = 0;             // > 0: the crop thinned by a voxel grid of this leaf size
  int outlier_neighbours = 0;     // > 0: statistical outlier removal over this many neighbours
  double outlier_stddev = 1.0;    // ... dropping points beyond mean + this many std-devs
  double normal_radius_m = 0.03;  // neighbourhood of each point's surface normal (VFH needs them)
  // Keep only the points on the hand's side of the plane through the wrist square to the
  // forearm (elbow -> wrist): the seed's cluster holds "part of the arm", whose length and angle
  // in the crop vary with posture and say nothing of the pose. Needs the wrist and elbow.
  bool wrist_cut = false;
  DescriptorKind descriptor = DescriptorKind::vfh;
  // The hand's depth along the sensor's ray, scaled about its centroid before describing (1 = as
  // seen). A Kinect's depth steps 11 to 26 mm at 2 to 3 m, coarser than a finger, while its image
  // plane resolves 4 to 6 mm: flattening keeps the silhouette and damps the depth noise.
  double depth_scale = 1.0;
  bool operator==(const ExtractionOptions&) const = default;
};

// How the rough crop finds the points near the joint. Both give the same points.
enum class CropMethod {
  kdtree,  // seed 004's way: a k-d tree over the whole cloud, one radius search
  scan,    // one pass over the cloud comparing squared distances: no tree to build
};

struct HandCloud {
  std::vector<geometry::Point3f> points;  // the hand's cluster, after the optional filters
  std::size_t cropped = 0;                // finite points within the crop radius
  std::size_t clusters = 0;               // clusters of an accepted size in the crop
  std::string reason;                     // why no hand was found; empty when one was
  bool found() const { return reason.empty(); }
};

// The finite points within `radius_m` of `joint`.
std::vector<geometry::Point3f> crop(const geometry::OrganisedCloud& cloud,
                                    const geometry::Point3f& joint, double radius_m,
                                    CropMethod method = CropMethod::scan);

// Euclidean clusters (PCL's EuclideanClusterExtraction): indices into `points`, each cluster
// within [min_points, max_points], largest first.
std::vector<std::vector<int>> euclidean_clusters(const std::vector<geometry::Point3f>& points,
                                                 double tolerance_m, std::size_t min_points,
                                                 std::size_t max_points);

// Crop, cluster, keep the cluster nearest the joint, filter. A non-finite joint, an empty crop
// or no cluster of an accepted size is a HandCloud with a reason, never an exception.
HandCloud extract_hand(const geometry::OrganisedCloud& cloud, const geometry::Point3f& joint,
                       const ExtractionOptions& options = {}, CropMethod method = CropMethod::scan);
// The same, then the wrist cut when the options ask for it and the arm has a wrist and elbow
// (without them the hand is used uncut: a tracker that gives no elbow still works).
HandCloud extract_hand(const geometry::OrganisedCloud& cloud, const ArmJoints& arm,
                       const ExtractionOptions& options, CropMethod method = CropMethod::scan);

// The VFH of a hand cluster seen from the sensor's origin; normals from `normal_radius_m`.
// std::invalid_argument when fewer than 3 points have a normal.
Descriptor vfh(const std::vector<geometry::Point3f>& hand, double normal_radius_m);
// Fewer points than this are not a hand to describe (after the wrist cut, say): PCL's ESF loops
// for ever on a few points that make no triangle.
inline constexpr std::size_t kMinDescribedPoints = 20;
// The ESF of a hand cluster (640 bins). std::invalid_argument for fewer than kMinDescribedPoints
// points or points on one line (no triangle for PCL's ESF to sample: it would never return).
Descriptor esf(const std::vector<geometry::Point3f>& hand);
// The descriptor the options name.
Descriptor describe(const std::vector<geometry::Point3f>& hand, const ExtractionOptions& options);

}  // namespace beckon::handpose
