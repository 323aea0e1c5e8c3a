// Small, nearly planar surface patches and which of them touch: the input of the convexity
// grouping. PCL's supervoxels play this role in LCCP, but building them costs far more than a
// frame period; an organized cloud gives patches almost for free (connected pixels of one image
// block), and an unorganized one gets them from a voxel grid.
#pragma once

#include <utility>
#include <vector>

#include <pcl/types.h>
#include <Eigen/Core>

#include "iropro/perception/types.h"

namespace iropro {
namespace perception {

struct SurfacePatch {
  pcl::Indices indices;  // cloud points in the patch
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();  // faces the sensor
  float curvature = 0.0f;                             // smallest eigenvalue / sum: 0 flat, 1/3 isotropic
  bool valid = false;                                 // enough points for a normal
  // Mean chromaticity (r, g, b over their sum): what colour, not how lit; brightness (mean
  // r + g + b) says whether it means anything (dark pixels have no reliable hue).
  Eigen::Vector3f chroma = Eigen::Vector3f::Constant(1.0f / 3.0f);
  float brightness = 0.0f;
};

// Chromaticity distance of two colours, or 0 when either is too dark to tell.
float chromaDistance(const Eigen::Vector3f& a, float brightness_a, const Eigen::Vector3f& b, float brightness_b);

struct PatchGraph {
  std::vector<SurfacePatch> patches;
  // Touching patch pairs (first < second), each once, with how many point pairs touch.
  std::vector<std::pair<int, int>> edges;
  std::vector<int> edge_weights;
};

// Patches of an organized cloud: the points of each block x block pixel tile, split where
// neighbouring pixels are farther apart in 3-D than the neighbour distance (depth edges).
// Patches touch where two pixels of different patches are image neighbours within that distance.
class OrganizedPatchBuilder {
 public:
  void setBlockSize(int pixels) { block_ = pixels < 2 ? 2 : pixels; }  // default 8
  void setNeighbourDistance(float metres) { max_distance_ = metres; }  // default 0.01
  // The distance allowed grows with range (Kinect noise and pixel spacing do): metres per metre
  // of range added to the neighbour distance (default 0).
  void setDistancePerMetre(float metres) { per_metre_ = metres; }
  // Sensor position in the cloud's frame: normals are turned towards it, range is measured from it.
  void setViewpoint(const Eigen::Vector3f& viewpoint) { viewpoint_ = viewpoint; }
  // Neighbouring pixels whose chromaticity differs by more than this are not one patch, so a
  // patch never straddles the border of two differently coloured objects (0 = colour unused).
  void setColorThreshold(float threshold) { color_threshold_ = threshold; }
  // `points`: the cloud indices to build patches from (the object candidates).
  PatchGraph build(const Cloud& cloud, const pcl::Indices& points) const;

 private:
  float color_threshold_ = 0.0f;
  int block_ = 8;
  float max_distance_ = 0.01f;
  float per_metre_ = 0.0f;
  Eigen::Vector3f viewpoint_ = Eigen::Vector3f::Zero();
};

// Patches of an unorganized cloud: points of one cubic cell of a grid that are connected
// (within the neighbour distance); cells touch where such connections cross them. Connectivity
// is decided between voxels of half the neighbour distance (see VoxelBins).
class VoxelPatchBuilder {
 public:
  void setCellSize(float metres) { cell_ = metres; }                   // default 0.02
  void setNeighbourDistance(float metres) { max_distance_ = metres; }  // default 0.01
  void setViewpoint(const Eigen::Vector3f& viewpoint) { viewpoint_ = viewpoint; }
  void setColorThreshold(float threshold) { color_threshold_ = threshold; }  // as above
  PatchGraph build(const Cloud& cloud, const pcl::Indices& points) const;

 private:
  float color_threshold_ = 0.0f;
  float cell_ = 0.02f;
  float max_distance_ = 0.01f;
  Eigen::Vector3f viewpoint_ = Eigen::Vector3f::Zero();
};

// Points binned into cubic voxels. The voxel centroids stand in for the points in neighbour
// searches: a dense unorganized cloud has ~25 points per 1 cm voxel of surface, and searching
// among the points themselves costs a hundred times more for the same answer at that scale.
struct VoxelBins {
  Cloud centroids;                    // one point per occupied voxel (mean position and colour)
  std::vector<pcl::Indices> members;  // the cloud indices in each voxel
};
VoxelBins binPoints(const Cloud& cloud, const pcl::Indices& points, float voxel);

// Fills centroid, normal and curvature of a patch from its points.
void computePatchGeometry(const Cloud& cloud, const Eigen::Vector3f& viewpoint, SurfacePatch& patch);

}  // namespace perception
}  // namespace iropro
