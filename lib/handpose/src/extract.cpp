// PCL's pieces behind extract.hpp: k-d tree radius search, Euclidean clustering, voxel grid,
// statistical outlier removal, normals and the VFH.
#include "beckon/handpose/extract.hpp"

#include <pcl/features/esf.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/vfh.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "pcl_convert.hpp"

namespace beckon::handpose {
namespace {

using geometry::Point3f;

double squared_distance(const Point3f& a, const Point3f& b) {
  const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
  return dx * dx + dy * dy + dz * dz;
}

std::vector<Point3f> crop_by_kdtree(const geometry::OrganisedCloud& cloud, const Point3f& joint,
                                    double radius_m) {
  const auto pcl_cloud = to_pcl(cloud.points, cloud.width, cloud.height);
  pcl::search::KdTree<pcl::PointXYZ> tree;  // skips the NaN points of a non-dense cloud
  tree.setInputCloud(pcl_cloud);
  pcl::Indices indices;
  std::vector<float> distances;
  tree.radiusSearch(pcl::PointXYZ(joint.x, joint.y, joint.z), radius_m, indices, distances);
  // Cloud order, so both methods give the same sequence (radiusSearch sorts by distance).
  std::sort(indices.begin(), indices.end());
  std::vector<Point3f> out;
  out.reserve(indices.size());
  for (const auto i : indices) out.push_back(cloud.points[static_cast<std::size_t>(i)]);
  return out;
}

std::vector<Point3f> crop_by_scan(const geometry::OrganisedCloud& cloud, const Point3f& joint,
                                  double radius_m) {
  const double r2 = radius_m * radius_m;
  std::vector<Point3f> out;
  for (const Point3f& p : cloud.points)
    // A NaN coordinate makes the comparison false, so missing depth never passes.
    if (squared_distance(p, joint) <= r2) out.push_back(p);
  return out;
}

}  // namespace

const char* to_string(DescriptorKind kind) { return kind == DescriptorKind::vfh ? "vfh" : "esf"; }
std::optional<DescriptorKind> parse_descriptor(std::string_view text) {
  if (text == "vfh") return DescriptorKind::vfh;
  if (text == "esf") return DescriptorKind::esf;
  return std::nullopt;
}

std::vector<Point3f> crop(const geometry::OrganisedCloud& cloud, const Point3f& joint,
                          double radius_m, CropMethod method) {
  if (cloud.points.size() != static_cast<std::size_t>(cloud.width) * cloud.height)
    throw std::invalid_argument("cloud: " + std::to_string(cloud.points.size()) + " points for " +
                                std::to_string(cloud.width) + "x" + std::to_string(cloud.height));
  if (!geometry::finite(joint) || !(radius_m > 0)) return {};
  return method == CropMethod::kdtree ? crop_by_kdtree(cloud, joint, radius_m)
                                      : crop_by_scan(cloud, joint, radius_m);
}

std::vector<std::vector<int>> euclidean_clusters(const std::vector<Point3f>& points,
                                                 double tolerance_m, std::size_t min_points,
                                                 std::size_t max_points) {
  if (points.empty()) return {};
  const auto pcl_cloud = to_pcl(points);
  const auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(pcl_cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setClusterTolerance(tolerance_m);
  extraction.setMinClusterSize(static_cast<pcl::uindex_t>(min_points));
  extraction.setMaxClusterSize(static_cast<pcl::uindex_t>(max_points));
  extraction.setSearchMethod(tree);
  extraction.setInputCloud(pcl_cloud);
  std::vector<pcl::PointIndices> found;
  extraction.extract(found);
  std::vector<std::vector<int>> clusters;
  clusters.reserve(found.size());
  for (const auto& c : found) clusters.emplace_back(c.indices.begin(), c.indices.end());
  return clusters;  // PCL sorts them largest first
}

HandCloud extract_hand(const geometry::OrganisedCloud& cloud, const Point3f& joint,
                       const ExtractionOptions& options, CropMethod method) {
  HandCloud hand;
  if (!geometry::finite(joint)) {
    hand.reason = "the hand joint is not a finite point";
    return hand;
  }
  std::vector<Point3f> near = crop(cloud, joint, options.crop_radius_m, method);
  hand.cropped = near.size();
  if (near.size() < options.min_cluster_points) {
    hand.reason = std::to_string(near.size()) + " points within " +
                  std::to_string(static_cast<int>(std::lround(options.crop_radius_m * 100))) +
                  " cm of the hand joint (fewer than " +
                  std::to_string(options.min_cluster_points) + ")";
    return hand;
  }
  // The voxel grid thins the crop before clustering: a hand at 1 m has ~2 mm between pixels, so
  // a 3 cm clustering radius and a normal's neighbourhood would each hold hundreds of points.
  // The cluster size limits count the crop's points, as the seed's did.
  std::size_t min_points = options.min_cluster_points, max_points = options.max_cluster_points;
  if (options.voxel_m > 0) {
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(to_pcl(near));
    const auto leaf = static_cast<float>(options.voxel_m);
    grid.setLeafSize(leaf, leaf, leaf);
    pcl::PointCloud<pcl::PointXYZ> thinned;
    grid.filter(thinned);
    const double kept = static_cast<double>(thinned.size()) / static_cast<double>(near.size());
    min_points =
        std::max<std::size_t>(3, static_cast<std::size_t>(static_cast<double>(min_points) * kept));
    max_points = std::max(
        min_points, static_cast<std::size_t>(std::ceil(static_cast<double>(max_points) * kept)));
    near = from_pcl(thinned);
  }
  const auto clusters =
      euclidean_clusters(near, options.cluster_tolerance_m, min_points, max_points);
  hand.clusters = clusters.size();
  if (clusters.empty()) {
    hand.reason = "no cluster of " + std::to_string(options.min_cluster_points) + " to " +
                  std::to_string(options.max_cluster_points) + " points near the hand joint";
    return hand;
  }
  // The cluster with the point nearest the joint: the hand the skeleton found, not the larger
  // chest or table behind it.
  std::size_t best = 0;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const int i : clusters[c]) {
      const double d2 = squared_distance(near[static_cast<std::size_t>(i)], joint);
      if (d2 < best_d2) best_d2 = d2, best = c;
    }
  hand.points.reserve(clusters[best].size());
  for (const int i : clusters[best]) hand.points.push_back(near[static_cast<std::size_t>(i)]);

  if (options.outlier_neighbours > 0) {
    auto filtered = to_pcl(hand.points);
    {
      pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
      sor.setInputCloud(filtered);
      sor.setMeanK(options.outlier_neighbours);
      sor.setStddevMulThresh(options.outlier_stddev);
      auto out = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
      sor.filter(*out);
      filtered = out;
    }
    hand.points = from_pcl(*filtered);
  }
  return hand;
}

HandCloud extract_hand(const geometry::OrganisedCloud& cloud, const ArmJoints& arm,
                       const ExtractionOptions& options, CropMethod method) {
  HandCloud hand = extract_hand(cloud, arm.hand, options, method);
  if (!hand.found() || !options.wrist_cut || !arm.wrist || !arm.elbow) return hand;
  const Point3f& w = *arm.wrist;
  const double ax = w.x - arm.elbow->x, ay = w.y - arm.elbow->y, az = w.z - arm.elbow->z;
  if (!(ax * ax + ay * ay + az * az > 1e-6)) return hand;  // no forearm direction: uncut
  std::vector<Point3f> kept;
  kept.reserve(hand.points.size());
  for (const Point3f& p : hand.points)
    if ((p.x - w.x) * ax + (p.y - w.y) * ay + (p.z - w.z) * az >= 0) kept.push_back(p);
  if (kept.size() < kMinDescribedPoints) {
    hand.reason = "only " + std::to_string(kept.size()) + " points beyond the wrist (" +
                  std::to_string(hand.points.size()) + " in the cluster)";
    hand.points.clear();
    return hand;
  }
  hand.points = std::move(kept);
  return hand;
}

namespace {

// Whether the points span a triangle: the one farthest from the first, then the one farthest
// from the line through both, off it by more than a thousandth of their distance.
bool spans_a_plane(const std::vector<Point3f>& points) {
  const Point3f& a = points.front();
  const auto squared = [](double x, double y, double z) { return x * x + y * y + z * z; };
  const Point3f* b = &a;
  for (const Point3f& p : points)
    if (squared(p.x - a.x, p.y - a.y, p.z - a.z) > squared(b->x - a.x, b->y - a.y, b->z - a.z)) b = &p;
  const double ux = b->x - a.x, uy = b->y - a.y, uz = b->z - a.z, length2 = squared(ux, uy, uz);
  if (!(length2 > 0)) return false;
  double farthest2 = 0;  // squared distance from the line, times length2
  for (const Point3f& p : points) {
    const double vx = p.x - a.x, vy = p.y - a.y, vz = p.z - a.z;
    farthest2 = std::max(farthest2, squared(uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx));
  }
  return farthest2 > 1e-6 * length2 * length2;
}

}  // namespace

Descriptor esf(const std::vector<Point3f>& hand) {
  if (hand.size() < kMinDescribedPoints)
    throw std::invalid_argument("esf: " + std::to_string(hand.size()) + " points (at least " +
                                std::to_string(kMinDescribedPoints) + ")");
  if (!spans_a_plane(hand)) throw std::invalid_argument("esf: the points lie on one line");
  const auto cloud = to_pcl(hand);
  pcl::ESFEstimation<pcl::PointXYZ, pcl::ESFSignature640> estimator;
  estimator.setInputCloud(cloud);
  pcl::PointCloud<pcl::ESFSignature640> signature;
  estimator.compute(signature);
  if (signature.empty()) throw std::invalid_argument("esf: PCL computed no signature");
  return Descriptor(std::begin(signature[0].histogram), std::end(signature[0].histogram));
}

namespace {

// Every point moved along the ray through the centroid so its depth offset is `scale` times.
std::vector<Point3f> scale_depth(const std::vector<Point3f>& hand, double scale) {
  double cx = 0, cy = 0, cz = 0;
  for (const Point3f& p : hand) cx += p.x, cy += p.y, cz += p.z;
  const double n = static_cast<double>(hand.size()), norm = std::sqrt(cx * cx + cy * cy + cz * cz);
  if (hand.empty() || norm <= 0) return hand;
  const double ux = cx / norm, uy = cy / norm, uz = cz / norm, along = norm / n;
  std::vector<Point3f> out;
  out.reserve(hand.size());
  for (const Point3f& p : hand) {
    const double d = (p.x * ux + p.y * uy + p.z * uz - along) * (1.0 - scale);
    out.push_back({static_cast<float>(p.x - d * ux), static_cast<float>(p.y - d * uy),
                   static_cast<float>(p.z - d * uz)});
  }
  return out;
}

}  // namespace

Descriptor describe(const std::vector<Point3f>& hand, const ExtractionOptions& options) {
  const std::vector<Point3f> seen = options.depth_scale == 1.0 ? hand : scale_depth(hand, options.depth_scale);
  return options.descriptor == DescriptorKind::esf ? esf(seen) : vfh(seen, options.normal_radius_m);
}

Descriptor vfh(const std::vector<Point3f>& hand, double normal_radius_m) {
  const auto cloud = to_pcl(hand);
  const auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(cloud);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  estimation.setInputCloud(cloud);
  estimation.setSearchMethod(tree);
  estimation.setRadiusSearch(normal_radius_m);
  estimation.setViewPoint(0, 0, 0);  // the sensor: normals face it
  pcl::PointCloud<pcl::Normal> normals;
  estimation.compute(normals);

  // A point too isolated for a normal has a NaN one; VFH would spread the NaN over every bin.
  auto kept = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  auto kept_normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
  for (std::size_t i = 0; i < normals.size(); ++i)
    if (std::isfinite(normals[i].normal_x) && std::isfinite(normals[i].normal_y) &&
        std::isfinite(normals[i].normal_z)) {
      kept->push_back((*cloud)[i]);
      kept_normals->push_back(normals[i]);
    }
  if (kept->size() < 3)
    throw std::invalid_argument("vfh: " + std::to_string(kept->size()) + " of " +
                                std::to_string(hand.size()) + " points have a normal");

  pcl::VFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> estimator;
  estimator.setInputCloud(kept);
  estimator.setInputNormals(kept_normals);
  const auto kept_tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  estimator.setSearchMethod(kept_tree);
  estimator.setViewPoint(0, 0, 0);
  pcl::PointCloud<pcl::VFHSignature308> signature;
  estimator.compute(signature);
  return Descriptor(std::begin(signature[0].histogram), std::end(signature[0].histogram));
}

}  // namespace beckon::handpose
