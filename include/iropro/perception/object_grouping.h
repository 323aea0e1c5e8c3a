// Turning object points into objects. Two ways:
//  * ConvexPatchGrouper: patches joined across convex or smooth connections and kept apart across
//    concave ones (PCL's LCCP criterion). Stacked and touching boxes meet at concave edges, so
//    they come out as separate objects where plain distance-based clustering merges them.
//  * EuclideanGrouper: plain distance-based clustering (PCL's EuclideanClusterExtraction), the
//    classic tabletop method, for comparison and for clouds with no usable viewpoint.
#pragma once

#include <vector>

#include <pcl/types.h>

#include "iropro/perception/surface_patches.h"
#include "iropro/perception/types.h"

namespace iropro {
namespace perception {

class ConvexPatchGrouper {
 public:
  // A concave connection whose normals differ by less than this still joins (degrees, default 10).
  void setConcavityTolerance(float degrees) { concavity_deg_ = degrees; }
  // LCCP's step test: patches with similar normals but offset along them do not join.
  // `patch_size` is the typical patch width in metres.
  void setSmoothnessCheck(bool on, float patch_size, float threshold = 0.1f) {
    smoothness_ = on;
    patch_size_ = patch_size;
    smoothness_threshold_ = threshold;
  }
  void setSanityCheck(bool on) { sanity_ = on; }
  // LCCP's extended convexity: k > 0 also looks k patches away before joining (default 0).
  void setKFactor(int k) { k_factor_ = k < 0 ? 0 : k; }
  // Segments of at most this many patches are merged into their largest neighbour (default 2).
  void setMinSegmentPatches(int n) { min_segment_patches_ = n < 0 ? 0 : n; }
  // true: PCL's LCCPSegmentation does the grouping (it supports the k factor); false (default):
  // the same convexity, sanity and smoothness criteria evaluated here on a union-find, which
  // skips LCCP's map and boost-graph bookkeeping (3-15 ms a frame, more than the rest of the
  // grouping) and gives the same groups for k = 0.
  void setUsePclLccp(bool on) { use_pcl_ = on; }
  // Touching patches whose chromaticity differs by more than this do not join, whatever their
  // shape (0 = colour unused; the PCL path ignores it). For scenes of plain-coloured objects.
  void setColorThreshold(float threshold) { color_threshold_ = threshold; }

  // One group id per patch (0..count-1), or -1 for a patch left out (no normal, touching
  // nothing that has one).
  std::vector<int> group(const PatchGraph& graph, int& count) const;

 private:
  float concavity_deg_ = 10.0f;
  bool smoothness_ = false;
  float patch_size_ = 0.015f;
  float smoothness_threshold_ = 0.1f;
  bool sanity_ = false;
  int k_factor_ = 0;
  int min_segment_patches_ = 2;
  bool use_pcl_ = false;
  float color_threshold_ = 0.0f;

  std::vector<int> groupWithPcl(const PatchGraph& graph, int& count) const;
  std::vector<int> groupDirect(const PatchGraph& graph, int& count) const;
  bool convex(const SurfacePatch& a, const SurfacePatch& b) const;
};

// Point sets of the groups (ids from ConvexPatchGrouper::group), after moving single points
// (cloud index, patch): the point joins that patch's group.
std::vector<pcl::Indices> pointsOfGroups(const PatchGraph& graph, const std::vector<int>& group, int count,
                                         const std::vector<std::pair<pcl::index_t, int>>& moves = {});

// Distance clustering runs on voxel centroids half the tolerance wide (see VoxelBins), so a
// dense cloud costs what a thinned one does.
class EuclideanGrouper {
 public:
  void setTolerance(float metres) { tolerance_ = metres; }  // default 0.01
  std::vector<pcl::Indices> group(const Cloud& cloud, const pcl::Indices& points) const;

 private:
  float tolerance_ = 0.01f;
};

}  // namespace perception
}  // namespace iropro
