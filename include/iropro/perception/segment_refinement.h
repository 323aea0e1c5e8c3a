// Second thoughts on the convexity grouping, from two facts about objects on a table:
//  * StackSplitter: what stands on a horizontal surface of a group is another object. A box
//    standing flush on another box meets it along a flat face, which convexity cannot cut; the
//    lower box's top around the upper one can (the "horizontal-surface step").
//  * OcclusionMerger: one surface seen in two pieces, with something nearer to the camera in
//    between, is one object (a box behind another, a flat box with a box standing on it).
// Both work on patch labels (one group id per patch) and return new ones.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "iropro/perception/surface_patches.h"
#include "iropro/perception/types.h"

namespace iropro {
namespace perception {

// A convex polygon in the x-y plane with signed distances (positive inside).
class ConvexPolygon {
 public:
  ConvexPolygon() = default;
  // Convex hull of the points (any order).
  explicit ConvexPolygon(const std::vector<Eigen::Vector2f>& points);
  bool empty() const { return edges_.empty(); }
  float signedDistance(const Eigen::Vector2f& p) const;

 private:
  struct Edge {
    float nx, ny, c;
  };
  std::vector<Edge> edges_;
};

// Relabels `group` to 0..count-1 by connected components of patches with the same label
// (-1 stays -1). Returns the new count.
int relabelConnected(const PatchGraph& graph, std::vector<int>& group);

class StackSplitter {
 public:
  void setMaxTilt(float radians) { max_tilt_ = radians; }           // horizontal: default 15 deg
  void setMinLevelPoints(std::size_t n) { min_level_points_ = n; }  // default 150
  void setStepHeight(float metres) { step_ = metres; }              // default 0.02
  void setMargin(float metres) { margin_ = metres; }                // default 0.015
  // Splits the groups (ids 0..count-1) in place; returns the new count. Points of a patch that
  // rise above the level it went to, into the outline of a higher level, are listed in `moves`
  // (cloud index, patch whose group it joins): the patch straddled the foot of the object
  // standing there.
  int split(const Cloud& cloud, const PatchGraph& graph, const TableModel& table, std::vector<int>& group, int count,
            std::vector<std::pair<pcl::index_t, int>>* moves = nullptr) const;

 private:
  float max_tilt_ = 15.0f * static_cast<float>(M_PI) / 180.0f;
  std::size_t min_level_points_ = 150;
  float step_ = 0.02f;
  float margin_ = 0.015f;
  float max_curvature_ = 0.02f;
};

class OcclusionMerger {
 public:
  void setMaxAngle(float radians) { max_angle_ = radians; }            // default 10 deg
  void setMaxPlaneDistance(float metres) { max_distance_ = metres; }   // default 0.015
  void setMinFacePoints(std::size_t n) { min_face_points_ = n; }       // default 150
  void setOccluderMargin(float metres) { occluder_margin_ = metres; }  // default 0.01
  // Merges groups of an organized cloud in place; returns the new count (unchanged for an
  // unorganized cloud). `viewpoint` is the sensor position in the cloud frame.
  int merge(const Cloud& cloud, const PatchGraph& graph, const Eigen::Vector3f& viewpoint, std::vector<int>& group,
            int count) const;

 private:
  float max_angle_ = 10.0f * static_cast<float>(M_PI) / 180.0f;
  float max_distance_ = 0.015f;
  std::size_t min_face_points_ = 150;
  float occluder_margin_ = 0.01f;
  float max_curvature_ = 0.02f;
};

// The inside of a cup, a bowl or an open pot is a concave surface facing the camera: convexity
// cuts it from the outside at the rim. A group whose own patches join mostly at concave angles
// is such an inside, and goes back to the group it touches most whose top is at its height.
class ContainerMerger {
 public:
  // Mean concavity of a group's inner connections (unit-free: normal difference along the
  // joining line) beyond which it is an inside (default 0.04).
  void setMinConcavity(float value) { min_concavity_ = value; }
  void setTopTolerance(float metres) { top_tolerance_ = metres; }  // default 0.03
  void setMinPatches(int n) { min_patches_ = n; }                  // default 4
  int merge(const Cloud& cloud, const PatchGraph& graph, const TableModel& table, std::vector<int>& group,
            int count) const;

 private:
  float min_concavity_ = 0.04f;
  float top_tolerance_ = 0.03f;
  int min_patches_ = 4;
};

// Where two groups meet, the patches along the seam straddle the crease and carry points of
// both (a patch is ~8 pixels wide). Each point of such a patch goes to the group whose nearby
// flat patch's plane it lies closest to, which puts the boundary on the crease itself.
class CreaseRefiner {
 public:
  void setMaxPlaneDistance(float metres) { max_distance_ = metres; }  // default 0.01
  // A point does not move to a patch whose colour differs from its own by more than this
  // (chromaticity; 0 = colour unused): a red cube's top is not a green roof's face.
  void setColorThreshold(float threshold) { color_threshold_ = threshold; }
  // Point moves (cloud index, patch whose group it joins), for pointsOfGroups.
  std::vector<std::pair<pcl::index_t, int>> refine(const Cloud& cloud, const PatchGraph& graph,
                                                   const std::vector<int>& group) const;

 private:
  float max_distance_ = 0.01f;
  float max_curvature_ = 0.01f;
  float min_angle_cos_ = 0.866f;  // planes of two groups compete when 30+ degrees apart
  float color_threshold_ = 0.0f;
};

// Groups of fewer than `min_points` points join the group they touch most (they are strips cut
// off along a crease, not objects), unless their colours differ by more than color_threshold
// (chromaticity of the two groups' points; 0 = colour unused). Returns the new count.
int absorbFragments(const PatchGraph& graph, std::vector<int>& group, int count, std::size_t min_points,
                    float color_threshold = 0.0f);

}  // namespace perception
}  // namespace iropro
