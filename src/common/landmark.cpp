#include "iropro/common/landmark.h"

#include <cmath>
#include <utility>

#include <tf2/LinearMath/Matrix3x3.h>
#include <tf2/LinearMath/Quaternion.h>

namespace iropro {

UprightBox canonicalize(const UprightBox& in) {
  UprightBox box = in;
  double yaw = std::remainder(box.yaw, M_PI);  // (-pi/2, pi/2]: a box is symmetric under pi
  if (yaw > M_PI / 4) {
    yaw -= M_PI / 2;
    std::swap(box.sx, box.sy);
  } else if (yaw <= -M_PI / 4) {
    yaw += M_PI / 2;
    std::swap(box.sx, box.sy);
  }
  box.yaw = yaw;
  return box;
}

Landmark makeLandmark(const std::string& name, const std::string& kind, const std::string& type, const UprightBox& box,
                      const std::string& frame, float r, float g, float b, uint32_t points) {
  Landmark lm;
  lm.name = name;
  lm.kind = kind;
  lm.type = type;
  lm.pose.header.frame_id = frame;
  lm.pose.pose.position.x = box.cx;
  lm.pose.pose.position.y = box.cy;
  lm.pose.pose.position.z = box.cz;
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, box.yaw);
  q.normalize();
  lm.pose.pose.orientation.x = q.x();
  lm.pose.pose.orientation.y = q.y();
  lm.pose.pose.orientation.z = q.z();
  lm.pose.pose.orientation.w = q.w();
  lm.size.x = box.sx;
  lm.size.y = box.sy;
  lm.size.z = box.sz;
  lm.color.r = r;
  lm.color.g = g;
  lm.color.b = b;
  lm.color.a = 1.0f;
  lm.point_count = points;
  return lm;
}

double landmarkYaw(const Landmark& lm) {
  const auto& o = lm.pose.pose.orientation;
  tf2::Quaternion q(o.x, o.y, o.z, o.w);
  double roll, pitch, yaw;
  tf2::Matrix3x3(q).getRPY(roll, pitch, yaw);
  return yaw;
}

}  // namespace iropro
