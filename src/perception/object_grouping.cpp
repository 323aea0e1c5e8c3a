#include "iropro/perception/object_grouping.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>

#include <pcl/PointIndices.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/lccp_segmentation.h>
#include <pcl/segmentation/supervoxel_clustering.h>

namespace iropro {
namespace perception {

static void attachInvalid(const PatchGraph& graph, std::vector<int>& group, float color_threshold);

namespace {

class Sets {
 public:
  explicit Sets(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int find(int a) {
    while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
    return a;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<int> parent_;
};

float angleDeg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const float c = a.normalized().dot(b.normalized());
  return std::acos(std::max(-1.0f, std::min(1.0f, c))) * 180.0f / static_cast<float>(M_PI);
}

}  // namespace

// LCCP's test (Stein et al., CVPR 2014) for a connection between two patches: convex when the
// normals open away from each other along the line joining the centroids, else only when they
// are within the concavity tolerance; optionally not across a step (smoothness) and not where
// the line runs along the planes' intersection (sanity: convexity is undefined there).
bool ConvexPatchGrouper::convex(const SurfacePatch& s, const SurfacePatch& t) const {
  if (concavity_deg_ < 0) return false;
  const Eigen::Vector3f d = s.centroid - t.centroid;  // target to source
  const float normal_angle = angleDeg(s.normal, t.normal);
  const Eigen::Vector3f ncross = s.normal.cross(t.normal);
  if (smoothness_) {
    const float expected = ncross.norm() * patch_size_;
    const float d1 = std::fabs(d.dot(s.normal)), d2 = std::fabs(d.dot(t.normal));
    if (std::min(d1, d2) > expected + smoothness_threshold_ * patch_size_) return false;
  }
  if (sanity_) {
    const float intersection = angleDeg(ncross, d);
    const float min_intersection = intersection < 90.0f ? intersection : 180.0f - intersection;
    const float threshold = 60.0f / (1.0f + std::exp(-0.25f * (normal_angle - 25.0f)));
    if (min_intersection < threshold) return false;
  }
  if (d.dot(s.normal) >= d.dot(t.normal)) return true;  // opening away: convex
  return normal_angle < concavity_deg_;
}

std::vector<int> ConvexPatchGrouper::groupDirect(const PatchGraph& graph, int& count) const {
  const int n = static_cast<int>(graph.patches.size());
  std::vector<int> group(n, -1);
  Sets sets(n);
  for (const auto& e : graph.edges) {
    const SurfacePatch& a = graph.patches[e.first];
    const SurfacePatch& b = graph.patches[e.second];
    if (!a.valid || !b.valid) continue;
    if (color_threshold_ > 0 && chromaDistance(a.chroma, a.brightness, b.chroma, b.brightness) > color_threshold_)
      continue;
    if (convex(a, b)) sets.unite(e.first, e.second);
  }
  // Segments of few patches join their largest neighbouring segment, smallest first, until
  // none is left (LCCP's merging of small segments).
  std::vector<int> size(n, 0);
  for (int i = 0; i < n; ++i)
    if (graph.patches[i].valid) ++size[sets.find(i)];
  if (min_segment_patches_ > 0) {
    for (bool merged = true; merged;) {
      merged = false;
      std::vector<int> best(n, -1);
      for (const auto& e : graph.edges) {
        const SurfacePatch& pa = graph.patches[e.first];
        const SurfacePatch& pb = graph.patches[e.second];
        if (!pa.valid || !pb.valid) continue;
        if (color_threshold_ > 0 &&
            chromaDistance(pa.chroma, pa.brightness, pb.chroma, pb.brightness) > color_threshold_)
          continue;  // not even a small segment crosses a colour edge
        const int a = sets.find(e.first), b = sets.find(e.second);
        if (a == b) continue;
        if (size[a] <= min_segment_patches_ && (best[a] < 0 || size[b] > size[best[a]])) best[a] = b;
        if (size[b] <= min_segment_patches_ && (best[b] < 0 || size[a] > size[best[b]])) best[b] = a;
      }
      for (int r = 0; r < n; ++r) {
        if (best[r] < 0 || sets.find(r) != r) continue;
        const int target = sets.find(best[r]);
        if (target == r) continue;
        const int total = size[r] + size[target];
        sets.unite(r, target);
        size[sets.find(r)] = total;
        merged = true;
      }
    }
  }
  std::vector<int> dense(n, -1);
  count = 0;
  for (int i = 0; i < n; ++i) {
    if (!graph.patches[i].valid) continue;
    const int r = sets.find(i);
    if (dense[r] < 0) dense[r] = count++;
    group[i] = dense[r];
  }
  return group;
}

std::vector<int> ConvexPatchGrouper::group(const PatchGraph& graph, int& count) const {
  const int n = static_cast<int>(graph.patches.size());
  count = 0;
  if (n == 0) return std::vector<int>();
  std::vector<int> group = use_pcl_ ? groupWithPcl(graph, count) : groupDirect(graph, count);
  attachInvalid(graph, group, use_pcl_ ? 0.0f : color_threshold_);
  return group;
}

std::vector<int> ConvexPatchGrouper::groupWithPcl(const PatchGraph& graph, int& count) const {
  const int n = static_cast<int>(graph.patches.size());
  std::vector<int> group(n, -1);
  count = 0;

  // LCCP sees the patches with a normal as its supervoxels (labels start at 1: 0 means none).
  std::map<std::uint32_t, pcl::Supervoxel<PointT>::Ptr> supervoxels;
  for (int i = 0; i < n; ++i) {
    const SurfacePatch& patch = graph.patches[i];
    if (!patch.valid) continue;
    pcl::Supervoxel<PointT>::Ptr sv(new pcl::Supervoxel<PointT>);
    sv->centroid_.getVector3fMap() = patch.centroid;
    sv->normal_.getNormalVector3fMap() = patch.normal;
    sv->normal_.curvature = patch.curvature;
    supervoxels[static_cast<std::uint32_t>(i + 1)] = sv;
  }
  std::multimap<std::uint32_t, std::uint32_t> adjacency;
  for (const auto& e : graph.edges) {
    if (!graph.patches[e.first].valid || !graph.patches[e.second].valid) continue;
    adjacency.emplace(static_cast<std::uint32_t>(e.first + 1), static_cast<std::uint32_t>(e.second + 1));
    adjacency.emplace(static_cast<std::uint32_t>(e.second + 1), static_cast<std::uint32_t>(e.first + 1));
  }

  if (!supervoxels.empty()) {
    pcl::LCCPSegmentation<PointT> lccp;
    lccp.setConcavityToleranceThreshold(concavity_deg_);
    lccp.setSanityCheck(sanity_);
    lccp.setSmoothnessCheck(smoothness_, patch_size_, patch_size_, smoothness_threshold_);
    lccp.setKFactor(static_cast<std::uint32_t>(k_factor_));
    lccp.setMinSegmentSize(static_cast<std::uint32_t>(min_segment_patches_));
    lccp.setInputSupervoxels(supervoxels, adjacency);
    lccp.segment();
    std::map<std::uint32_t, std::uint32_t> sv_to_segment;
    lccp.getSupervoxelToSegmentMap(sv_to_segment);
    std::map<std::uint32_t, int> dense;
    for (const auto& kv : sv_to_segment) {
      auto it = dense.find(kv.second);
      if (it == dense.end()) it = dense.emplace(kv.second, count++).first;
      group[static_cast<int>(kv.first) - 1] = it->second;
    }
  }

  return group;
}

// Patches without a normal (a few pixels at an edge) join the group they touch most.
// (Not across a colour edge, when colour is in use: a few pixels of a red cube's rim are not
// part of the green roof beside them.)
static void attachInvalid(const PatchGraph& graph, std::vector<int>& group, float color_threshold) {
  const int n = static_cast<int>(graph.patches.size());
  std::vector<std::vector<std::pair<int, int>>> touching(n);
  for (std::size_t k = 0; k < graph.edges.size(); ++k) {
    touching[graph.edges[k].first].emplace_back(graph.edges[k].second, graph.edge_weights[k]);
    touching[graph.edges[k].second].emplace_back(graph.edges[k].first, graph.edge_weights[k]);
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (int i = 0; i < n; ++i) {
      if (group[i] >= 0) continue;
      int best = -1, best_weight = 0;
      for (const auto& t : touching[i]) {
        if (group[t.first] < 0 || t.second <= best_weight) continue;
        const SurfacePatch& a = graph.patches[i];
        const SurfacePatch& b = graph.patches[t.first];
        if (color_threshold > 0 && chromaDistance(a.chroma, a.brightness, b.chroma, b.brightness) > color_threshold)
          continue;
        best = group[t.first];
        best_weight = t.second;
      }
      if (best >= 0) {
        group[i] = best;
        changed = true;
      }
    }
  }
}

std::vector<pcl::Indices> pointsOfGroups(const PatchGraph& graph, const std::vector<int>& group, int count,
                                         const std::vector<std::pair<pcl::index_t, int>>& moves) {
  std::vector<pcl::Indices> out(count > 0 ? count : 0);
  // Moved points: a look-up table over the range of their indices.
  pcl::index_t lo = std::numeric_limits<pcl::index_t>::max(), hi = -1;
  for (const auto& m : moves) {
    lo = std::min(lo, m.first);
    hi = std::max(hi, m.first);
  }
  std::vector<int> moved_to(hi >= lo ? static_cast<std::size_t>(hi - lo + 1) : 0, -1);
  for (const auto& m : moves) moved_to[m.first - lo] = m.second;
  std::vector<std::size_t> sizes(out.size(), 0);
  for (std::size_t i = 0; i < graph.patches.size(); ++i)
    if (group[i] >= 0) sizes[group[i]] += graph.patches[i].indices.size();
  for (std::size_t g = 0; g < out.size(); ++g) out[g].reserve(sizes[g] + 64);
  for (std::size_t i = 0; i < graph.patches.size(); ++i) {
    if (group[i] < 0) continue;
    for (const auto idx : graph.patches[i].indices) {
      int g = group[i];
      if (idx >= lo && idx <= hi) {
        const int to = moved_to[idx - lo];
        if (to >= 0 && group[to] >= 0 && group[to] < count) g = group[to];
      }
      out[g].push_back(idx);
    }
  }
  return out;
}

std::vector<pcl::Indices> EuclideanGrouper::group(const Cloud& cloud, const pcl::Indices& points) const {
  std::vector<pcl::Indices> out;
  if (points.empty()) return out;
  // Clusters of voxel centroids (half the tolerance wide), then every point with its voxel.
  const VoxelBins bins = binPoints(cloud, points, 0.5f * tolerance_);
  Cloud::ConstPtr input(&bins.centroids, [](const Cloud*) {});
  pcl::search::KdTree<PointT>::Ptr tree(new pcl::search::KdTree<PointT>(false));
  tree->setInputCloud(input);
  pcl::EuclideanClusterExtraction<PointT> ec;
  ec.setClusterTolerance(tolerance_);
  ec.setMinClusterSize(1);
  ec.setMaxClusterSize(std::numeric_limits<pcl::uindex_t>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(input);
  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);
  out.reserve(clusters.size());
  for (const auto& c : clusters) {
    pcl::Indices members;
    for (const auto v : c.indices) members.insert(members.end(), bins.members[v].begin(), bins.members[v].end());
    std::sort(members.begin(), members.end());
    out.push_back(std::move(members));
  }
  return out;
}

}  // namespace perception
}  // namespace iropro
