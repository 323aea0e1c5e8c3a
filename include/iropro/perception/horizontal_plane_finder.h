// The table is the dominant horizontal plane: found by RANSAC on a subsample (a 640x480 frame
// has ~200k points, and a plane needs only a few thousand to be located), then refitted by least
// squares on every candidate point so its height is as good as the full cloud allows.
#pragma once

#include <string>

#include <pcl/types.h>
#include <Eigen/Core>

#include "iropro/perception/types.h"

namespace iropro {
namespace perception {

struct PlaneFit {
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();  // unit, on the side of the up axis
  float offset = 0.0f;                                // signed distance of p: normal.dot(p) + offset
  pcl::Indices inliers;                               // full-resolution points within the band
};

class HorizontalPlaneFinder {
 public:
  // The direction the plane normal must be close to (default +z: the cloud is in `base`).
  void setUpAxis(const Eigen::Vector3f& axis) { up_ = axis.normalized(); }
  // Largest allowed angle between the plane normal and the up axis (radians; default 10 deg).
  void setMaxAngle(float radians) { max_angle_ = radians; }
  // RANSAC inlier band (metres; default 0.03: Kinect tables are warped and noisy at 1-2 m).
  void setInlierDistance(float metres) { inlier_distance_ = metres; }
  // Band of the least-squares refit and of the reported inliers (default 0.01).
  void setRefineDistance(float metres) { refine_distance_ = metres; }
  // Fewest full-resolution inliers a table needs (default 5000).
  void setMinInliers(std::size_t n) { min_inliers_ = n; }
  // RANSAC sees every stride-th row and column of an organized cloud, or one point in stride^2
  // of an unorganized one (default 4).
  void setSampleStride(int stride) { stride_ = stride < 1 ? 1 : stride; }
  void setMaxIterations(int n) { max_iterations_ = n; }

  // Fits the plane to `candidates` (indices of finite points of `cloud`). Returns false, with the
  // reason in *why, when no plane within the angle gathers enough inliers.
  bool find(const Cloud& cloud, const pcl::Indices& candidates, PlaneFit& plane, std::string* why = nullptr) const;

 private:
  Eigen::Vector3f up_ = Eigen::Vector3f::UnitZ();
  float max_angle_ = 10.0f * static_cast<float>(M_PI) / 180.0f;
  float inlier_distance_ = 0.03f;
  float refine_distance_ = 0.01f;
  std::size_t min_inliers_ = 5000;
  int stride_ = 4;
  int max_iterations_ = 200;
};

}  // namespace perception
}  // namespace iropro
