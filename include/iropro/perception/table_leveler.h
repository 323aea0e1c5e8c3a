// A cloud recorded by a camera of unknown mount (the mOSD and PCL test clouds) has no `base`.
// The table itself gives one: its plane fixes "up", the camera's view direction fixes "forward".
#pragma once

#include <string>

#include <Eigen/Geometry>

#include "iropro/perception/types.h"

namespace iropro {
namespace perception {

class TableLeveler {
 public:
  // Rough up direction in the cloud's frame (default (0, -1, 0): the optical frame's y is down).
  void setUpHint(const Eigen::Vector3f& up) { up_ = up.normalized(); }
  // How far the camera may be tilted from that hint (radians, default 60 deg).
  void setMaxTilt(float radians) { max_tilt_ = radians; }
  void setInlierDistance(float metres) { inlier_distance_ = metres; }  // default 0.02
  void setMinInliers(std::size_t n) { min_inliers_ = n; }              // default 5000
  void setSampleStride(int stride) { stride_ = stride; }               // default 6
  // Only points this close to the sensor take part (metres, default 3; 0 = all).
  void setMaxRange(float metres) { max_range_ = metres; }

  // The transform from the cloud's frame to a levelled frame: z along the plane normal (towards
  // the sensor), origin on the plane below the sensor, x the view direction (cloud +z) projected
  // on the plane. False, with the reason, when no plane is found.
  bool estimate(const Cloud& cloud, Eigen::Isometry3f& cloud_to_level, std::string* why = nullptr) const;

 private:
  Eigen::Vector3f up_ = -Eigen::Vector3f::UnitY();
  float max_tilt_ = 60.0f * static_cast<float>(M_PI) / 180.0f;
  float inlier_distance_ = 0.02f;
  std::size_t min_inliers_ = 5000;
  int stride_ = 6;
  float max_range_ = 3.0f;
};

}  // namespace perception
}  // namespace iropro
