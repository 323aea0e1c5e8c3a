#include "iropro/perception/surface_patches.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

#include <pcl/common/centroid.h>
#include <pcl/common/eigen.h>
#include <pcl/search/kdtree.h>

namespace iropro {
namespace perception {

namespace {

// Disjoint sets over 0..n-1 with path halving; small and allocation-free after construction.
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int find(int a) {
    while (parent_[a] != a) {
      parent_[a] = parent_[parent_[a]];
      a = parent_[a];
    }
    return a;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    parent_[a] = b;
  }

 private:
  std::vector<int> parent_;
};

constexpr int kMinPatchPoints = 6;

// Sorted, counted patch pairs from a list of (a, b) keys.
void collectEdges(std::vector<std::uint64_t>& keys, PatchGraph& graph) {
  std::sort(keys.begin(), keys.end());
  for (std::size_t k = 0; k < keys.size();) {
    std::size_t end = k;
    while (end < keys.size() && keys[end] == keys[k]) ++end;
    graph.edges.emplace_back(static_cast<int>(keys[k] >> 32), static_cast<int>(keys[k] & 0xffffffffu));
    graph.edge_weights.push_back(static_cast<int>(end - k));
    k = end;
  }
}

std::uint64_t edgeKey(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}

constexpr float kMinBrightness = 90.0f;  // r + g + b below this: too dark for a hue

Eigen::Vector3f chromaOf(const PointT& p, float& brightness) {
  brightness = static_cast<float>(p.r) + p.g + p.b;
  if (brightness <= 0) return Eigen::Vector3f::Constant(1.0f / 3.0f);
  return Eigen::Vector3f(p.r, p.g, p.b) / brightness;
}

}  // namespace

float chromaDistance(const Eigen::Vector3f& a, float brightness_a, const Eigen::Vector3f& b, float brightness_b) {
  if (brightness_a < kMinBrightness || brightness_b < kMinBrightness) return 0.0f;
  return (a - b).norm();
}

void computePatchGeometry(const Cloud& cloud, const Eigen::Vector3f& viewpoint, SurfacePatch& patch) {
  patch.valid = false;
  if (patch.indices.empty()) return;
  Eigen::Vector3f chroma_sum = Eigen::Vector3f::Zero();
  float brightness_sum = 0.0f;
  for (const auto i : patch.indices) {
    float b;
    chroma_sum += chromaOf(cloud[i], b);
    brightness_sum += b;
  }
  patch.chroma = chroma_sum / static_cast<float>(patch.indices.size());
  patch.brightness = brightness_sum / static_cast<float>(patch.indices.size());
  EIGEN_ALIGN16 Eigen::Matrix3f cov;
  Eigen::Vector4f centroid;
  const unsigned n = pcl::computeMeanAndCovarianceMatrix(cloud, patch.indices, cov, centroid);
  patch.centroid = centroid.head<3>();
  if (n < static_cast<unsigned>(kMinPatchPoints)) return;
  Eigen::Matrix3f vectors;
  Eigen::Vector3f values;
  pcl::eigen33(cov, vectors, values);  // ascending eigenvalues
  const float sum = values.sum();
  // A line of points (second eigenvalue ~0) has no defined normal.
  if (!(sum > 0.0f) || values(1) < 1e-8f) return;
  Eigen::Vector3f normal = vectors.col(0).normalized();
  if (!normal.allFinite()) return;
  if (normal.dot(viewpoint - patch.centroid) < 0) normal = -normal;
  patch.normal = normal;
  patch.curvature = values(0) / sum;
  patch.valid = true;
}

PatchGraph OrganizedPatchBuilder::build(const Cloud& cloud, const pcl::Indices& points) const {
  PatchGraph graph;
  const int width = static_cast<int>(cloud.width);
  const int height = static_cast<int>(cloud.height);
  const int n = static_cast<int>(points.size());
  if (n == 0 || !cloud.isOrganized()) return graph;

  // Pixel -> position in `points` (-1: not a candidate).
  std::vector<int> slot(static_cast<std::size_t>(width) * height, -1);
  for (int k = 0; k < n; ++k) slot[points[k]] = k;

  const float base2 = max_distance_ * max_distance_;
  auto close = [&](int i, int j) {
    const auto& a = cloud[i];
    const auto& b = cloud[j];
    const float dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
    const float d2 = dx * dx + dy * dy + dz * dz;
    if (per_metre_ <= 0.0f) return d2 <= base2;
    const float range = (a.getVector3fMap() - viewpoint_).norm();
    const float tol = max_distance_ + per_metre_ * range;
    return d2 <= tol * tol;
  };

  auto sameColor = [&](int i, int j) {
    if (color_threshold_ <= 0.0f) return true;
    float bi, bj;
    const Eigen::Vector3f ci = chromaOf(cloud[i], bi), cj = chromaOf(cloud[j], bj);
    return chromaDistance(ci, bi, cj, bj) <= color_threshold_;
  };

  // 1. Union neighbouring close pixels of the same block (and colour, if asked).
  DisjointSets sets(n);
  for (int k = 0; k < n; ++k) {
    const int i = points[k];
    const int u = i % width, v = i / width;
    if (u + 1 < width && (u + 1) / block_ == u / block_) {
      const int s = slot[i + 1];
      if (s >= 0 && close(i, i + 1) && sameColor(i, i + 1)) sets.unite(k, s);
    }
    if (v + 1 < height && (v + 1) / block_ == v / block_) {
      const int s = slot[i + width];
      if (s >= 0 && close(i, i + width) && sameColor(i, i + width)) sets.unite(k, s);
    }
  }

  // 2. One patch per set (sizes counted first, so each patch allocates once).
  std::vector<int> patch_of(n, -1);
  std::vector<int> root_patch(n, -1);
  std::vector<int> sizes;
  for (int k = 0; k < n; ++k) {
    const int r = sets.find(k);
    if (root_patch[r] < 0) {
      root_patch[r] = static_cast<int>(sizes.size());
      sizes.push_back(0);
    }
    patch_of[k] = root_patch[r];
    ++sizes[patch_of[k]];
  }
  graph.patches.resize(sizes.size());
  for (std::size_t i = 0; i < sizes.size(); ++i) graph.patches[i].indices.reserve(sizes[i]);
  for (int k = 0; k < n; ++k) graph.patches[patch_of[k]].indices.push_back(points[k]);

  // 3. Touching pixels across block borders connect their patches.
  std::vector<std::uint64_t> keys;
  for (int k = 0; k < n; ++k) {
    const int i = points[k];
    const int u = i % width, v = i / width;
    if (u + 1 < width && (u + 1) / block_ != u / block_) {
      const int s = slot[i + 1];
      if (s >= 0 && patch_of[s] != patch_of[k] && close(i, i + 1)) keys.push_back(edgeKey(patch_of[k], patch_of[s]));
    }
    if (v + 1 < height && (v + 1) / block_ != v / block_) {
      const int s = slot[i + width];
      if (s >= 0 && patch_of[s] != patch_of[k] && close(i, i + width))
        keys.push_back(edgeKey(patch_of[k], patch_of[s]));
    }
  }
  collectEdges(keys, graph);

  for (auto& patch : graph.patches) computePatchGeometry(cloud, viewpoint_, patch);
  return graph;
}

VoxelBins binPoints(const Cloud& cloud, const pcl::Indices& points, float voxel) {
  VoxelBins bins;
  if (points.empty() || !(voxel > 0)) return bins;
  struct Keyed {
    std::int64_t key;
    pcl::index_t index;
  };
  std::vector<Keyed> keyed;
  keyed.reserve(points.size());
  const float inv = 1.0f / voxel;
  for (const auto i : points) {
    const auto& p = cloud[i];
    // 21 bits per axis: +-1 million voxels, a kilometre at 1 mm.
    const std::int64_t x = static_cast<std::int64_t>(std::floor(p.x * inv)) + (1 << 20);
    const std::int64_t y = static_cast<std::int64_t>(std::floor(p.y * inv)) + (1 << 20);
    const std::int64_t z = static_cast<std::int64_t>(std::floor(p.z * inv)) + (1 << 20);
    keyed.push_back({(x << 42) | (y << 21) | z, i});
  }
  std::sort(keyed.begin(), keyed.end(),
            [](const Keyed& a, const Keyed& b) { return a.key < b.key || (a.key == b.key && a.index < b.index); });
  for (std::size_t k = 0; k < keyed.size();) {
    std::size_t end = k;
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    Eigen::Vector3f rgb = Eigen::Vector3f::Zero();
    pcl::Indices members;
    while (end < keyed.size() && keyed[end].key == keyed[k].key) {
      const auto& p = cloud[keyed[end].index];
      sum += p.getVector3fMap();
      rgb += Eigen::Vector3f(p.r, p.g, p.b);
      members.push_back(keyed[end].index);
      ++end;
    }
    const float n = static_cast<float>(end - k);
    PointT c;
    c.getVector3fMap() = sum / n;
    c.r = static_cast<std::uint8_t>(rgb.x() / n);
    c.g = static_cast<std::uint8_t>(rgb.y() / n);
    c.b = static_cast<std::uint8_t>(rgb.z() / n);
    c.a = 255;
    bins.centroids.push_back(c);
    bins.members.push_back(std::move(members));
    k = end;
  }
  bins.centroids.width = static_cast<std::uint32_t>(bins.centroids.size());
  bins.centroids.height = 1;
  return bins;
}

PatchGraph VoxelPatchBuilder::build(const Cloud& cloud, const pcl::Indices& points) const {
  PatchGraph graph;
  if (points.empty()) return graph;
  const VoxelBins bins = binPoints(cloud, points, 0.5f * max_distance_);
  const Cloud& nodes = bins.centroids;
  const int n = static_cast<int>(nodes.size());

  auto cellOf = [&](const PointT& p) {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x / cell_)), static_cast<int>(std::floor(p.y / cell_)),
                           static_cast<int>(std::floor(p.z / cell_)));
  };
  std::vector<Eigen::Vector3i> cells(n);
  for (int k = 0; k < n; ++k) cells[k] = cellOf(nodes[k]);

  Cloud::ConstPtr input(&nodes, [](const Cloud*) {});
  pcl::search::KdTree<PointT> tree(false);
  tree.setInputCloud(input);
  DisjointSets sets(n);
  std::vector<std::pair<int, int>> crossing;
  pcl::Indices found;
  std::vector<float> distances;
  for (int k = 0; k < n; ++k) {
    tree.radiusSearch(nodes[k], max_distance_, found, distances);
    for (const auto s : found) {
      if (s <= k) continue;
      if (cells[s] == cells[k]) {
        if (color_threshold_ > 0.0f) {
          float bk, bs;
          const Eigen::Vector3f ck = chromaOf(nodes[k], bk), cs = chromaOf(nodes[s], bs);
          if (chromaDistance(ck, bk, cs, bs) > color_threshold_) {
            crossing.emplace_back(k, s);
            continue;
          }
        }
        sets.unite(k, s);
      } else {
        crossing.emplace_back(k, s);
      }
    }
  }
  std::vector<int> patch_of(n, -1);
  std::vector<int> root_patch(n, -1);
  for (int k = 0; k < n; ++k) {
    const int r = sets.find(k);
    if (root_patch[r] < 0) {
      root_patch[r] = static_cast<int>(graph.patches.size());
      graph.patches.emplace_back();
    }
    patch_of[k] = root_patch[r];
    auto& dst = graph.patches[patch_of[k]].indices;
    dst.insert(dst.end(), bins.members[k].begin(), bins.members[k].end());
  }
  std::vector<std::uint64_t> keys;
  for (const auto& c : crossing)
    if (patch_of[c.first] != patch_of[c.second]) keys.push_back(edgeKey(patch_of[c.first], patch_of[c.second]));
  collectEdges(keys, graph);
  for (auto& patch : graph.patches) computePatchGeometry(cloud, viewpoint_, patch);
  return graph;
}

}  // namespace perception
}  // namespace iropro
