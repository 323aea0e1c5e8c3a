#include "iropro/perception/object_grouping.h"

#include <algorithm>
#include <map>
#include <set>

#include <pcl/PointIndices.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/lccp_segmentation.h>
#include <pcl/segmentation/supervoxel_clustering.h>

namespace iropro {
namespace perception {

std::vector<int> ConvexPatchGrouper::group(const PatchGraph& graph, int& count) const {
  const int n = static_cast<int>(graph.patches.size());
  std::vector<int> group(n, -1);
  count = 0;
  if (n == 0) return group;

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
    adjacency.emplace(static_cast<std::uint32_t>(e.first + 1),
                      static_cast<std::uint32_t>(e.second + 1));
    adjacency.emplace(static_cast<std::uint32_t>(e.second + 1),
                      static_cast<std::uint32_t>(e.first + 1));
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

  // Patches without a normal (a few pixels at an edge) join the group they touch most.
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
      for (const auto& t : touching[i])
        if (group[t.first] >= 0 && t.second > best_weight) {
          best = group[t.first];
          best_weight = t.second;
        }
      if (best >= 0) {
        group[i] = best;
        changed = true;
      }
    }
  }
  return group;
}

std::vector<pcl::Indices> pointsOfGroups(
    const PatchGraph& graph, const std::vector<int>& group, int count,
    const std::vector<std::pair<pcl::index_t, int>>& moves) {
  std::vector<pcl::Indices> out(count > 0 ? count : 0);
  std::vector<std::pair<pcl::index_t, int>> sorted = moves;
  std::sort(sorted.begin(), sorted.end());
  auto movedTo = [&](pcl::index_t idx) {
    const auto it = std::lower_bound(sorted.begin(), sorted.end(), std::make_pair(idx, -1));
    return (it != sorted.end() && it->first == idx) ? it->second : -1;
  };
  for (std::size_t i = 0; i < graph.patches.size(); ++i) {
    if (group[i] < 0) continue;
    for (const auto idx : graph.patches[i].indices) {
      const int to = sorted.empty() ? -1 : movedTo(idx);
      const int g = to >= 0 ? group[to] : -1;
      out[g >= 0 && g < count ? g : group[i]].push_back(idx);
    }
  }
  for (auto& g : out) std::sort(g.begin(), g.end());
  return out;
}

std::vector<pcl::Indices> EuclideanGrouper::group(const Cloud& cloud,
                                                  const pcl::Indices& points) const {
  std::vector<pcl::Indices> out;
  if (points.empty()) return out;
  Cloud::ConstPtr input(&cloud, [](const Cloud*) {});
  pcl::IndicesPtr subset(new pcl::Indices(points));
  pcl::search::KdTree<PointT>::Ptr tree(new pcl::search::KdTree<PointT>(false));
  tree->setInputCloud(input, subset);
  pcl::EuclideanClusterExtraction<PointT> ec;
  ec.setClusterTolerance(tolerance_);
  ec.setMinClusterSize(1);
  ec.setMaxClusterSize(std::numeric_limits<pcl::uindex_t>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(input);
  ec.setIndices(subset);
  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);
  out.reserve(clusters.size());
  for (auto& c : clusters) {
    std::sort(c.indices.begin(), c.indices.end());
    out.push_back(std::move(c.indices));
  }
  return out;
}

}  // namespace perception
}  // namespace iropro
