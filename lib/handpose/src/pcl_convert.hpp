// Between beckon's plain points and PCL's clouds (private to lib/handpose).
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <memory>
#include <vector>

#include "beckon/geometry/cloud.hpp"

namespace beckon::handpose {

inline pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl(const std::vector<geometry::Point3f>& points,
                                                  std::uint32_t width = 0,
                                                  std::uint32_t height = 1) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(points.size());
  bool dense = true;
  for (std::size_t i = 0; i < points.size(); ++i) {
    (*cloud)[i] = pcl::PointXYZ(points[i].x, points[i].y, points[i].z);
    dense = dense && geometry::finite(points[i]);
  }
  cloud->width = width ? width : static_cast<std::uint32_t>(points.size());
  cloud->height = width ? height : 1;
  cloud->is_dense = dense;
  return cloud;
}

inline std::vector<geometry::Point3f> from_pcl(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  std::vector<geometry::Point3f> out;
  out.reserve(cloud.size());
  for (const auto& p : cloud) out.push_back({p.x, p.y, p.z});
  return out;
}

}  // namespace beckon::handpose
