#include "iropro/perception/segment_refinement.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <numeric>
#include <queue>

#include <opencv2/imgproc.hpp>

namespace iropro {
namespace perception {

namespace {

// A point this far above a horizontal surface is no longer on it (Kinect noise at 1 m is a few
// millimetres).
constexpr float kAboveLevel = 0.006f;

std::vector<std::vector<std::pair<int, int>>> neighbourLists(const PatchGraph& graph) {
  std::vector<std::vector<std::pair<int, int>>> nb(graph.patches.size());
  for (std::size_t k = 0; k < graph.edges.size(); ++k) {
    nb[graph.edges[k].first].emplace_back(graph.edges[k].second, graph.edge_weights[k]);
    nb[graph.edges[k].second].emplace_back(graph.edges[k].first, graph.edge_weights[k]);
  }
  return nb;
}

class GroupSets {
 public:
  explicit GroupSets(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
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

// Maps labels through a union-find and renumbers them densely.
int applyUnion(GroupSets& sets, std::vector<int>& group, int count) {
  std::vector<int> dense(count, -1);
  int next = 0;
  for (int& g : group) {
    if (g < 0) continue;
    const int r = sets.find(g);
    if (dense[r] < 0) dense[r] = next++;
    g = dense[r];
  }
  return next;
}

}  // namespace

ConvexPolygon::ConvexPolygon(const std::vector<Eigen::Vector2f>& points) {
  if (points.size() < 3) return;
  std::vector<cv::Point2f> in;
  in.reserve(points.size());
  for (const auto& p : points) in.emplace_back(p.x(), p.y());
  std::vector<cv::Point2f> hull;
  cv::convexHull(in, hull, /*clockwise=*/false);
  if (hull.size() < 3) return;
  // OpenCV's "counter-clockwise" is in image axes (y down); check the orientation ourselves.
  double area2 = 0;
  for (std::size_t k = 0; k < hull.size(); ++k) {
    const auto& a = hull[k];
    const auto& b = hull[(k + 1) % hull.size()];
    area2 += static_cast<double>(a.x) * b.y - static_cast<double>(b.x) * a.y;
  }
  if (area2 < 0) std::reverse(hull.begin(), hull.end());
  for (std::size_t k = 0; k < hull.size(); ++k) {
    const auto& a = hull[k];
    const auto& b = hull[(k + 1) % hull.size()];
    float dx = b.x - a.x, dy = b.y - a.y;
    const float len = std::sqrt(dx * dx + dy * dy);
    if (len <= 0) continue;
    dx /= len;
    dy /= len;
    edges_.push_back({-dy, dx, dy * a.x - dx * a.y});
  }
}

float ConvexPolygon::signedDistance(const Eigen::Vector2f& p) const {
  float d = std::numeric_limits<float>::max();
  for (const auto& e : edges_) d = std::min(d, e.nx * p.x() + e.ny * p.y() + e.c);
  return edges_.empty() ? -std::numeric_limits<float>::max() : d;
}

int relabelConnected(const PatchGraph& graph, std::vector<int>& group) {
  const int n = static_cast<int>(graph.patches.size());
  GroupSets sets(n);
  for (const auto& e : graph.edges)
    if (group[e.first] >= 0 && group[e.first] == group[e.second]) sets.unite(e.first, e.second);
  std::vector<int> dense(n, -1);
  int next = 0;
  for (int i = 0; i < n; ++i) {
    if (group[i] < 0) continue;
    const int r = sets.find(i);
    if (dense[r] < 0) dense[r] = next++;
    group[i] = dense[r];
  }
  return next;
}

int StackSplitter::split(const Cloud& cloud, const PatchGraph& graph, const TableModel& table, std::vector<int>& group,
                         int count, std::vector<std::pair<pcl::index_t, int>>* moves) const {
  const int n = static_cast<int>(graph.patches.size());
  const float cos_tilt = std::cos(max_tilt_);
  std::vector<std::vector<int>> members(count);
  for (int i = 0; i < n; ++i)
    if (group[i] >= 0) members[group[i]].push_back(i);
  std::vector<float> height(n);
  for (int i = 0; i < n; ++i) height[i] = table.heightOf(graph.patches[i].centroid);

  const auto nb = neighbourLists(graph);
  std::vector<int> result = group;
  std::vector<std::pair<pcl::index_t, int>> pending;  // (point, target patch)
  int next = count;                                   // new labels beyond the old ones; renumbered at the end
  bool changed = false;
  for (int g = 0; g < count; ++g) {
    // Horizontal patches of the group, by height, chained into levels 1 cm apart at most.
    std::vector<int> flat;
    for (const int i : members[g]) {
      const SurfacePatch& p = graph.patches[i];
      if (p.valid && p.curvature < max_curvature_ && std::fabs(p.normal.dot(table.normal)) >= cos_tilt)
        flat.push_back(i);
    }
    if (flat.size() < 2) continue;
    std::sort(flat.begin(), flat.end(), [&](int a, int b) { return height[a] < height[b]; });
    struct Level {
      float height;
      std::size_t points;
      ConvexPolygon hull;
    };
    std::vector<Level> levels;
    for (std::size_t k = 0; k < flat.size();) {
      std::size_t end = k + 1;
      while (end < flat.size() && height[flat[end]] - height[flat[end - 1]] <= 0.01f) ++end;
      std::size_t points = 0;
      double weighted = 0;
      std::vector<Eigen::Vector2f> xy;
      for (std::size_t j = k; j < end; ++j) {
        const SurfacePatch& p = graph.patches[flat[j]];
        points += p.indices.size();
        weighted += static_cast<double>(height[flat[j]]) * p.indices.size();
        for (const auto idx : p.indices) xy.emplace_back(cloud[idx].x, cloud[idx].y);
      }
      if (points >= min_level_points_)
        levels.push_back({static_cast<float>(weighted / points), points, ConvexPolygon(xy)});
      k = end;
    }
    if (levels.size() < 2) continue;
    // Does anything of the group rise from a level that is not its top?
    bool stacked = false;
    for (std::size_t l = 0; l + 1 < levels.size() && !stacked; ++l) {
      for (const int i : members[g]) {
        if (height[i] <= levels[l].height + step_) continue;
        const Eigen::Vector2f c = graph.patches[i].centroid.head<2>();
        if (levels[l].hull.signedDistance(c) > margin_) {
          stacked = true;
          break;
        }
      }
    }
    if (!stacked) continue;
    // Each patch goes to the lowest level at or above it whose outline holds it. A patch that
    // no outline holds (the side of a box seen at an angle, a strip along a crease) takes the
    // level of the neighbour it touches most among those at or above it; what is left (an
    // object whose top is hidden) is labelled apart, and connectivity sorts it out.
    std::vector<int> level_of(n, -2);  // -2: not in this group
    for (const int i : members[g]) {
      const Eigen::Vector2f c = graph.patches[i].centroid.head<2>();
      level_of[i] = -1;
      for (std::size_t l = 0; l < levels.size(); ++l) {
        if (levels[l].height < height[i] - 0.01f) continue;
        if (levels[l].hull.signedDistance(c) < -margin_) continue;
        level_of[i] = static_cast<int>(l);  // levels ascend: the first fit is the lowest
        break;
      }
    }
    for (bool grew = true; grew;) {
      grew = false;
      for (const int i : members[g]) {
        if (level_of[i] != -1) continue;
        int best = -1, best_weight = 0;
        for (const auto& e : nb[i]) {
          const int l = level_of[e.first];
          if (l < 0 || levels[l].height < height[i] - 0.01f) continue;
          if (e.second > best_weight) {
            best = l;
            best_weight = e.second;
          }
        }
        if (best >= 0) {
          level_of[i] = best;
          grew = true;
        }
      }
    }
    const int first = next;
    next += static_cast<int>(levels.size()) + 1;
    for (const int i : members[g])
      result[i] = first + (level_of[i] >= 0 ? level_of[i] : static_cast<int>(levels.size()));
    // Points above their patch's level that a higher level's outline holds belong up there;
    // the target is a patch of that level touching this one (or any of it), named by patch
    // until the final labels exist.
    for (const int i : members[g]) {
      const int l = level_of[i];
      if (l < 0) continue;
      for (const auto idx : graph.patches[i].indices) {
        const auto& pt = cloud[idx];
        const float h = table.heightOf(pt.getVector3fMap());
        if (h <= levels[l].height + kAboveLevel) continue;
        for (std::size_t up = l + 1; up < levels.size(); ++up) {
          if (levels[up].height < h - 0.01f) continue;
          if (levels[up].hull.signedDistance(Eigen::Vector2f(pt.x, pt.y)) < -margin_) continue;
          int target = -1;
          for (const auto& e : nb[i])
            if (level_of[e.first] == static_cast<int>(up)) target = e.first;
          for (std::size_t m = 0; target < 0 && m < members[g].size(); ++m)
            if (level_of[members[g][m]] == static_cast<int>(up)) target = members[g][m];
          if (target >= 0) pending.emplace_back(idx, target);
          break;
        }
      }
    }
    changed = true;
  }
  if (!changed) return count;
  group = result;
  const int split_count = relabelConnected(graph, group);
  if (moves) moves->insert(moves->end(), pending.begin(), pending.end());
  return split_count;
}

int OcclusionMerger::merge(const Cloud& cloud, const PatchGraph& graph, const Eigen::Vector3f& viewpoint,
                           std::vector<int>& group, int count) const {
  if (!cloud.isOrganized() || count < 2) return count;
  const int n = static_cast<int>(graph.patches.size());
  const int width = static_cast<int>(cloud.width), height = static_cast<int>(cloud.height);
  const auto nb = neighbourLists(graph);
  const float cos_angle = std::cos(max_angle_);

  // Planar faces of each group: region growing over flat patches with close normals.
  struct Face {
    int group;
    Eigen::Vector3f normal;
    float offset;
    std::size_t points;
    std::vector<int> patches;
    Eigen::Vector3f centroid;
  };
  std::vector<Face> faces;
  std::vector<char> seen(n, 0);
  for (int s = 0; s < n; ++s) {
    const SurfacePatch& sp = graph.patches[s];
    if (seen[s] || group[s] < 0 || !sp.valid || sp.curvature >= max_curvature_) continue;
    Face face{group[s], Eigen::Vector3f::Zero(), 0.0f, 0, {}, Eigen::Vector3f::Zero()};
    std::queue<int> todo;
    todo.push(s);
    seen[s] = 1;
    Eigen::Vector3f centroid_sum = Eigen::Vector3f::Zero();
    while (!todo.empty()) {
      const int i = todo.front();
      todo.pop();
      const SurfacePatch& p = graph.patches[i];
      face.patches.push_back(i);
      face.points += p.indices.size();
      face.normal += p.normal * static_cast<float>(p.indices.size());
      centroid_sum += p.centroid * static_cast<float>(p.indices.size());
      for (const auto& e : nb[i]) {
        const int j = e.first;
        const SurfacePatch& q = graph.patches[j];
        if (seen[j] || group[j] != face.group || !q.valid || q.curvature >= max_curvature_) continue;
        if (p.normal.dot(q.normal) < cos_angle) continue;
        if (std::fabs(p.normal.dot(q.centroid - p.centroid)) > max_distance_) continue;
        seen[j] = 1;
        todo.push(j);
      }
    }
    if (face.points < min_face_points_) continue;
    face.normal.normalize();
    face.centroid = centroid_sum / static_cast<float>(face.points);
    face.offset = -face.normal.dot(face.centroid);
    faces.push_back(std::move(face));
  }
  if (faces.size() < 2) return count;

  // Image position of each patch (mean pixel).
  std::vector<Eigen::Vector2f> pixel(n, Eigen::Vector2f::Zero());
  for (int i = 0; i < n; ++i) {
    const auto& idx = graph.patches[i].indices;
    if (idx.empty()) continue;
    Eigen::Vector2f sum = Eigen::Vector2f::Zero();
    for (const auto k : idx) sum += Eigen::Vector2f(static_cast<float>(k % width), static_cast<float>(k / width));
    pixel[i] = sum / static_cast<float>(idx.size());
  }
  std::vector<int> label_of_pixel(static_cast<std::size_t>(width) * height, -1);
  for (int i = 0; i < n; ++i)
    if (group[i] >= 0)
      for (const auto k : graph.patches[i].indices) label_of_pixel[k] = group[i];

  // True when the image line between two patches crosses only the two groups, invalid pixels
  // and things nearer to the camera than the face plane, and at least some of the latter.
  auto hiddenGap = [&](const Face& f, int a, int b, int ga, int gb) {
    const Eigen::Vector2f pa = pixel[a], pb = pixel[b];
    const int steps = static_cast<int>(std::ceil((pb - pa).cwiseAbs().maxCoeff()));
    int occluders = 0, invalid = 0, blocked = 0, total = 0;
    for (int s = 1; s < steps; ++s) {
      const Eigen::Vector2f q = pa + (pb - pa) * (static_cast<float>(s) / steps);
      const int u = static_cast<int>(std::lround(q.x())), v = static_cast<int>(std::lround(q.y()));
      if (u < 0 || v < 0 || u >= width || v >= height) return false;
      const int k = v * width + u;
      ++total;
      const int l = label_of_pixel[k];
      if (l == ga || l == gb) continue;
      const auto& pt = cloud[k];
      if (!std::isfinite(pt.x) || !std::isfinite(pt.y) || !std::isfinite(pt.z)) {
        ++invalid;
        continue;
      }
      const Eigen::Vector3f x = pt.getVector3fMap();
      const Eigen::Vector3f d = (x - viewpoint).normalized();
      const float denom = f.normal.dot(d);
      if (std::fabs(denom) < 1e-3f) {
        ++blocked;
        continue;
      }
      const float t = -(f.normal.dot(viewpoint) + f.offset) / denom;
      const float range = (x - viewpoint).norm();
      if (range < t - occluder_margin_) ++occluders;
      else ++blocked;
    }
    return occluders > 0 && blocked * 50 <= total && invalid * 2 <= total;
  };

  GroupSets sets(count);
  for (std::size_t a = 0; a < faces.size(); ++a) {
    for (std::size_t b = a + 1; b < faces.size(); ++b) {
      const Face& fa = faces[a];
      const Face& fb = faces[b];
      if (fa.group == fb.group || sets.find(fa.group) == sets.find(fb.group)) continue;
      if (fa.normal.dot(fb.normal) < cos_angle) continue;
      // Coplanar: each face's centroid lies close to the other's plane.
      if (std::fabs(fb.normal.dot(fa.centroid) + fb.offset) > max_distance_ ||
          std::fabs(fa.normal.dot(fb.centroid) + fa.offset) > max_distance_)
        continue;
      // The closest patches in the image, and the line between them.
      int best_a = -1, best_b = -1;
      float best = std::numeric_limits<float>::max();
      for (const int i : fa.patches)
        for (const int j : fb.patches) {
          const float d = (pixel[i] - pixel[j]).squaredNorm();
          if (d < best) {
            best = d;
            best_a = i;
            best_b = j;
          }
        }
      if (best_a >= 0 && hiddenGap(fa, best_a, best_b, fa.group, fb.group)) sets.unite(fa.group, fb.group);
    }
  }
  const int merged = applyUnion(sets, group, count);
  return merged;
}

int ContainerMerger::merge(const Cloud& cloud, const PatchGraph& graph, const TableModel& table,
                           std::vector<int>& group, int count) const {
  if (count < 2) return count;
  // Per group: the weighted mean signed convexity of its inner connections, its patch count,
  // its top.
  std::vector<double> convexity(count, 0.0), weight(count, 0.0);
  std::vector<int> patches(count, 0);
  std::vector<float> top(count, -std::numeric_limits<float>::max());
  for (std::size_t i = 0; i < graph.patches.size(); ++i) {
    if (group[i] < 0) continue;
    ++patches[group[i]];
    for (const auto idx : graph.patches[i].indices)
      top[group[i]] = std::max(top[group[i]], table.heightOf(cloud[idx].getVector3fMap()));
  }
  std::map<std::pair<int, int>, int> touch;
  for (std::size_t k = 0; k < graph.edges.size(); ++k) {
    const int i = graph.edges[k].first, j = graph.edges[k].second;
    const int a = group[i], b = group[j];
    if (a < 0 || b < 0) continue;
    if (a != b) {
      touch[{std::min(a, b), std::max(a, b)}] += graph.edge_weights[k];
      continue;
    }
    const SurfacePatch& p = graph.patches[i];
    const SurfacePatch& q = graph.patches[j];
    if (!p.valid || !q.valid) continue;
    const Eigen::Vector3f d = p.centroid - q.centroid;
    const float len = d.norm();
    if (len <= 0) continue;
    // Positive where the surface bends away from the viewer (convex), negative where it
    // bends towards it (concave, the inside of a container seen from above).
    convexity[a] += (p.normal - q.normal).dot(d) / len * graph.edge_weights[k];
    weight[a] += graph.edge_weights[k];
  }
  GroupSets sets(count);
  for (int g = 0; g < count; ++g) {
    if (patches[g] < min_patches_ || weight[g] <= 0) continue;
    if (convexity[g] / weight[g] > -min_concavity_) continue;
    int best = -1, best_weight = 0;
    for (const auto& kv : touch) {
      const int other = kv.first.first == g ? kv.first.second : (kv.first.second == g ? kv.first.first : -1);
      if (other < 0 || std::fabs(top[other] - top[g]) > top_tolerance_) continue;
      if (kv.second > best_weight) {
        best = other;
        best_weight = kv.second;
      }
    }
    if (best >= 0) sets.unite(g, best);
  }
  return applyUnion(sets, group, count);
}

std::vector<std::pair<pcl::index_t, int>> CreaseRefiner::refine(const Cloud& cloud, const PatchGraph& graph,
                                                                const std::vector<int>& group) const {
  std::vector<std::pair<pcl::index_t, int>> moves;
  const int n = static_cast<int>(graph.patches.size());
  const auto nb = neighbourLists(graph);
  for (int i = 0; i < n; ++i) {
    if (group[i] < 0) continue;
    bool seam = false;
    for (const auto& e : nb[i])
      if (group[e.first] >= 0 && group[e.first] != group[i]) seam = true;
    if (!seam) continue;
    // Planes of the flat patches around (and of this one, if flat), with their groups.
    struct Plane {
      Eigen::Vector3f normal, centroid;
      int group, patch;
    };
    std::vector<Plane> planes;
    auto consider = [&](int j) {
      const SurfacePatch& q = graph.patches[j];
      if (group[j] >= 0 && q.valid && q.curvature < max_curvature_)
        planes.push_back({q.normal, q.centroid, group[j], j});
    };
    consider(i);
    for (const auto& e : nb[i]) consider(e.first);
    // Planes of other groups nearly parallel to one of this group's tell nothing about the
    // seam (boxes standing flush): only clearly different faces compete for the points.
    std::vector<Plane> competing;
    for (const auto& pl : planes) {
      bool distinct = true;
      if (pl.group != group[i])
        for (const auto& own : planes)
          if (own.group == group[i] && std::fabs(own.normal.dot(pl.normal)) > min_angle_cos_) distinct = false;
      if (distinct) competing.push_back(pl);
    }
    planes.swap(competing);
    bool other = false, own = false;
    for (const auto& pl : planes) {
      other |= pl.group != group[i];
      own |= pl.group == group[i];
    }
    if (!other || !own) continue;
    for (const auto idx : graph.patches[i].indices) {
      const Eigen::Vector3f x = cloud[idx].getVector3fMap();
      float best = max_distance_;
      const Plane* nearest = nullptr;
      for (const auto& pl : planes) {
        const float d = std::fabs(pl.normal.dot(x - pl.centroid));
        if (d < best) {
          best = d;
          nearest = &pl;
        }
      }
      if (!nearest || nearest->group == group[i]) continue;
      if (color_threshold_ > 0.0f) {
        const auto& pt = cloud[idx];
        const float b = static_cast<float>(pt.r) + pt.g + pt.b;
        Eigen::Vector3f chroma = Eigen::Vector3f::Constant(1.0f / 3.0f);
        if (b > 0) chroma = Eigen::Vector3f(pt.r, pt.g, pt.b) / b;
        const SurfacePatch& target = graph.patches[nearest->patch];
        if (chromaDistance(chroma, b, target.chroma, target.brightness) > color_threshold_) continue;
      }
      moves.emplace_back(idx, nearest->patch);
    }
  }
  return moves;
}

int absorbFragments(const PatchGraph& graph, std::vector<int>& group, int count, std::size_t min_points,
                    float color_threshold) {
  if (count < 2) return count;
  std::vector<std::size_t> size(count, 0);
  std::vector<Eigen::Vector3f> chroma(count, Eigen::Vector3f::Zero());
  std::vector<float> brightness(count, 0.0f);
  for (std::size_t i = 0; i < graph.patches.size(); ++i) {
    if (group[i] < 0) continue;
    const SurfacePatch& p = graph.patches[i];
    const float n = static_cast<float>(p.indices.size());
    size[group[i]] += p.indices.size();
    chroma[group[i]] += p.chroma * n;
    brightness[group[i]] += p.brightness * n;
  }
  for (int g = 0; g < count; ++g)
    if (size[g] > 0) {
      chroma[g] /= static_cast<float>(size[g]);
      brightness[g] /= static_cast<float>(size[g]);
    }
  GroupSets sets(count);
  // Touch weights between groups.
  std::map<std::pair<int, int>, int> touch;
  for (std::size_t k = 0; k < graph.edges.size(); ++k) {
    const int a = group[graph.edges[k].first], b = group[graph.edges[k].second];
    if (a < 0 || b < 0 || a == b) continue;
    touch[{std::min(a, b), std::max(a, b)}] += graph.edge_weights[k];
  }
  // Smallest fragments first, each into the neighbour it touches most (by current roots).
  std::vector<int> order(count);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return size[a] < size[b]; });
  std::vector<std::size_t> root_size = size;
  for (const int g : order) {
    const int r = sets.find(g);
    if (root_size[r] >= min_points) continue;
    std::map<int, int> weight;
    for (const auto& kv : touch) {
      const int a = sets.find(kv.first.first), b = sets.find(kv.first.second);
      if (a == b) continue;
      if (a == r) weight[b] += kv.second;
      else if (b == r) weight[a] += kv.second;
    }
    int best = -1, best_weight = 0;
    for (const auto& kv : weight) {
      if (kv.second <= best_weight) continue;
      if (color_threshold > 0 &&
          chromaDistance(chroma[g], brightness[g], chroma[kv.first], brightness[kv.first]) > color_threshold)
        continue;
      best = kv.first;
      best_weight = kv.second;
    }
    if (best < 0) continue;
    const std::size_t total = root_size[r] + root_size[best];
    sets.unite(r, best);
    root_size[sets.find(r)] = total;
  }
  return applyUnion(sets, group, count);
}

}  // namespace perception
}  // namespace iropro
