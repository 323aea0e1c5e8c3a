#include "iropro/perception/table_leveler.h"

#include <cmath>

#include "iropro/perception/horizontal_plane_finder.h"

namespace iropro {
namespace perception {

bool TableLeveler::estimate(const Cloud& cloud, Eigen::Isometry3f& cloud_to_level, std::string* why) const {
  pcl::Indices finite;
  finite.reserve(cloud.size());
  const Eigen::Vector3f sensor = cloud.sensor_origin_.head<3>();
  const float max_range2 = max_range_ * max_range_;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    if (max_range_ > 0 && (p.getVector3fMap() - sensor).squaredNorm() > max_range2) continue;
    finite.push_back(static_cast<pcl::index_t>(i));
  }
  HorizontalPlaneFinder finder;
  finder.setUpAxis(up_);
  finder.setMaxAngle(max_tilt_);
  finder.setInlierDistance(inlier_distance_);
  finder.setRefineDistance(inlier_distance_ * 0.5f);
  finder.setMinInliers(min_inliers_);
  finder.setSampleStride(stride_);
  PlaneFit plane;
  std::string reason;
  if (!finder.find(cloud, finite, plane, &reason)) {
    if (why) *why = "cannot level the cloud: " + reason;
    return false;
  }
  // The sensor must be above the table: the normal points to the sensor's side.
  Eigen::Vector3f z = plane.normal;
  float offset = plane.offset;
  if (z.dot(sensor) + offset < 0) {
    z = -z;
    offset = -offset;
  }
  Eigen::Vector3f forward = Eigen::Vector3f::UnitZ();
  Eigen::Vector3f x = forward - forward.dot(z) * z;
  if (x.norm() < 1e-3f) x = Eigen::Vector3f::UnitX() - z.x() * z;  // looking straight down
  x.normalize();
  const Eigen::Vector3f y = z.cross(x);
  Eigen::Matrix3f rotation;
  rotation.row(0) = x;
  rotation.row(1) = y;
  rotation.row(2) = z;
  const Eigen::Vector3f foot = sensor - (z.dot(sensor) + offset) * z;
  cloud_to_level = Eigen::Isometry3f::Identity();
  cloud_to_level.linear() = rotation;
  cloud_to_level.translation() = -rotation * foot;
  return true;
}

}  // namespace perception
}  // namespace iropro
