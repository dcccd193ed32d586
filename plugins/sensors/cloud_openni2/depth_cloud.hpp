// A depth image as an organised cloud in the sensor frame of skeleton.openni2 (REP 103), with
// OpenNI2's own depth-to-world conversion: no OpenNI2 needed, so it is tested without a camera.
#pragma once

#include <cstddef>
#include <cstdint>

#include "beckon/geometry/cloud.hpp"

namespace beckon::cloud_openni2 {

struct DepthImage {
  const std::uint16_t* pixels = nullptr;  // row-major depth, 0 = no depth
  std::uint32_t width = 0, height = 0;
  std::size_t stride_bytes = 0;   // bytes per row (>= 2 * width)
  double metres_per_unit = 1e-3;  // ONI_PIXEL_FORMAT_DEPTH_1_MM: 1e-3, DEPTH_100_UM: 1e-4
};

struct Optics {
  double horizontal_fov =
      1.0170747;  // radians (ONI_STREAM_PROPERTY_HORIZONTAL_FOV): PS1080, 58.3 deg
  double vertical_fov = 0.7919896;  // radians (ONI_STREAM_PROPERTY_VERTICAL_FOV): 45.4 deg
  bool mirrored = false;  // the stream is mirrored: OpenNI's x points to the sensor's left
};

// Point (column, row) of the cloud is pixel (column, row) of the image; no depth gives NaN.
//
// OpenNI world coordinates exactly as oniCoordinateConverterDepthToWorld computes them (OpenNI2
// Source/Core/OniStream.cpp, convertDepthToWorldCoordinates):
//   X = (column / width - 0.5) * Z * 2 tan(hfov / 2),  Y = (0.5 - row / height) * Z * 2 tan(vfov /
//   2)
// with Z the depth (x to the image's right, y up, z away from the sensor); NiTE2 gives its joints
// in the same coordinates. Then exactly skeleton.openni2's to_sensor_frame: x ahead = Z, y left =
// -X (+X when mirrored), z up = Y, metres. So a tracked hand lands on its own points.
geometry::OrganisedCloud depth_to_cloud(const DepthImage& depth, const Optics& optics);

}  // namespace beckon::cloud_openni2
