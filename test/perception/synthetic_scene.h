// Synthetic tabletop clouds for the perception tests: boxes on a table, ray-cast through a
// pinhole camera (the work cell's torso Kinect by default), so counts and sizes are known exactly.
#pragma once

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "iropro/perception/types.h"

namespace iropro {
namespace perception {
namespace testing {

struct SceneBox {
  Eigen::Vector3f center;  // base frame
  Eigen::Vector3f size;
  float yaw = 0.0f;
  std::uint8_t r = 200, g = 60, b = 60;
};

struct PinholeCamera {
  int width = 640, height = 480;
  float fx = 525.0f, fy = 525.0f, cx = 319.5f, cy = 239.5f;
  // base <- camera_link, the work cell's mount (config/workcell.yaml: camera).
  Eigen::Vector3f xyz{0.189f, 0.04f, 0.775f};
  float yaw = -0.014f, pitch = 0.876f, roll = -0.014f;

  static PinholeCamera scaled(int width, int height) {
    PinholeCamera c;
    const float s = static_cast<float>(width) / 640.0f;
    c.width = width;
    c.height = height;
    c.fx = c.fy = 525.0f * s;
    c.cx = (width - 1) * 0.5f;
    c.cy = (height - 1) * 0.5f;
    return c;
  }
  // base <- camera optical frame (z forward, x right, y down).
  Eigen::Isometry3f opticalToBase() const {
    Eigen::Matrix3f link =
        (Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()) * Eigen::AngleAxisf(pitch, Eigen::Vector3f::UnitY()) *
         Eigen::AngleAxisf(roll, Eigen::Vector3f::UnitX()))
            .toRotationMatrix();
    Eigen::Matrix3f optical_to_link;
    optical_to_link << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    Eigen::Isometry3f t = Eigen::Isometry3f::Identity();
    t.linear() = link * optical_to_link;
    t.translation() = xyz;
    return t;
  }
};

struct SceneTable {
  float z = -0.18f;  // work cell table top in base
  float x_min = 0.42f, x_max = 1.02f, y_min = -0.6f, y_max = 0.6f;
  bool present = true;
};

// Distance along the ray to the box, or +inf (slab test in the box's own frame).
inline float hitBox(const SceneBox& box, const Eigen::Vector3f& o, const Eigen::Vector3f& d) {
  const Eigen::Matrix3f to_box = Eigen::AngleAxisf(-box.yaw, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  const Eigen::Vector3f ob = to_box * (o - box.center), db = to_box * d;
  float t0 = 0.0f, t1 = std::numeric_limits<float>::max();
  for (int a = 0; a < 3; ++a) {
    const float half = 0.5f * box.size[a];
    if (std::fabs(db[a]) < 1e-9f) {
      if (std::fabs(ob[a]) > half) return std::numeric_limits<float>::infinity();
      continue;
    }
    float ta = (-half - ob[a]) / db[a], tb = (half - ob[a]) / db[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::numeric_limits<float>::infinity();
  }
  return t0 > 0 ? t0 : std::numeric_limits<float>::infinity();
}

// The organized cloud the camera sees, in its optical frame (NaN where the ray hits nothing).
// depth_noise: relative Gaussian noise on range (0 = exact).
inline Cloud renderScene(const std::vector<SceneBox>& boxes, const SceneTable& table, const PinholeCamera& cam,
                         float depth_noise = 0.0f, unsigned seed = 1) {
  Cloud cloud(cam.width, cam.height);
  cloud.is_dense = false;
  const Eigen::Isometry3f to_base = cam.opticalToBase();
  const Eigen::Vector3f o = to_base.translation();
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, depth_noise > 0 ? depth_noise : 1.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3f ray_opt((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0f);
      const Eigen::Vector3f d = to_base.linear() * ray_opt;
      float best = std::numeric_limits<float>::infinity();
      std::uint8_t r = 0, g = 0, b = 0;
      if (table.present && d.z() < 0) {
        const float t = (table.z - o.z()) / d.z();
        const Eigen::Vector3f p = o + t * d;
        if (p.x() >= table.x_min && p.x() <= table.x_max && p.y() >= table.y_min && p.y() <= table.y_max) {
          best = t;
          r = 150;
          g = 120;
          b = 90;
        }
      }
      for (const auto& box : boxes) {
        const float t = hitBox(box, o, d);
        if (t < best) {
          best = t;
          r = box.r;
          g = box.g;
          b = box.b;
        }
      }
      PointT& pt = cloud(u, v);
      if (!std::isfinite(best)) {
        pt.x = pt.y = pt.z = nan;
        continue;
      }
      if (depth_noise > 0) best *= 1.0f + noise(rng);
      pt.getVector3fMap() = best * ray_opt;  // the optical-frame point: range along the ray
      pt.r = r;
      pt.g = g;
      pt.b = b;
      pt.a = 255;
    }
  }
  return cloud;
}

// The finite points only, in a scrambled order (what an unorganized cloud looks like).
inline Cloud unorganized(const Cloud& organized, unsigned seed = 7) {
  Cloud out;
  for (const auto& p : organized.points)
    if (std::isfinite(p.x)) out.push_back(p);
  std::mt19937 rng(seed);
  std::shuffle(out.points.begin(), out.points.end(), rng);
  out.width = static_cast<std::uint32_t>(out.size());
  out.height = 1;
  out.is_dense = true;
  return out;
}

// The work cell's objects (config/workcell.yaml object_types), standing on the table.
inline SceneBox cube(float x, float y, float yaw = 0.0f, float bottom = -0.18f) {
  return {Eigen::Vector3f(x, y, bottom + 0.025f), Eigen::Vector3f(0.066f, 0.066f, 0.05f), yaw, 217, 51, 51};
}
inline SceneBox baseBlock(float x, float y, float yaw = 0.0f, float bottom = -0.18f) {
  return {Eigen::Vector3f(x, y, bottom + 0.02f), Eigen::Vector3f(0.04f, 0.11f, 0.04f), yaw, 51, 102, 217};
}
inline SceneBox roof(float x, float y, float yaw = 0.0f, float bottom = -0.18f) {
  return {Eigen::Vector3f(x, y, bottom + 0.025f), Eigen::Vector3f(0.04f, 0.067f, 0.05f), yaw, 51, 179, 77};
}

}  // namespace testing
}  // namespace perception
}  // namespace iropro
