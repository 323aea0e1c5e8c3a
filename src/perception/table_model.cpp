#include "iropro/perception/table_model.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace iropro {
namespace perception {

TableModel TableModelBuilder::build(const Cloud& cloud, const PlaneFit& plane) const {
  TableModel table;
  table.normal = plane.normal;
  table.offset = plane.offset;
  table.inlier_count = plane.inliers.size();

  const std::size_t n = plane.inliers.size();
  const std::size_t step = n > max_hull_points_ ? (n + max_hull_points_ - 1) / max_hull_points_ : 1;
  std::vector<cv::Point2f> points;
  points.reserve(n / step + 1);
  for (std::size_t k = 0; k < n; k += step) {
    const auto& p = cloud[plane.inliers[k]];
    points.emplace_back(p.x, p.y);
  }
  if (points.size() < 3) return table;
  std::vector<cv::Point2f> hull;
  cv::convexHull(points, hull, /*clockwise=*/false);
  table.hull.reserve(hull.size());
  for (const auto& h : hull) table.hull.emplace_back(h.x, h.y);

  const cv::RotatedRect rect = cv::minAreaRect(hull);
  UprightBox extent;
  extent.cx = rect.center.x;
  extent.cy = rect.center.y;
  extent.sx = rect.size.width;
  extent.sy = rect.size.height;
  extent.yaw = rect.angle * M_PI / 180.0;
  extent.cz = table.surfaceZ(rect.center.x, rect.center.y);
  extent.sz = 0.0;
  table.extent = canonicalize(extent);
  return table;
}

pcl::Indices AboveTableSelector::select(const Cloud& cloud, const pcl::Indices& candidates,
                                        const TableModel& table) const {
  pcl::Indices out;
  if (table.hull.size() < 3) return out;
  // The hull as inward edge normals: a point is inside a convex polygon when it is on the inner
  // side of every edge.
  struct Edge {
    float nx, ny, c;
  };
  std::vector<Edge> edges;
  const std::size_t m = table.hull.size();
  edges.reserve(m);
  float xmin = std::numeric_limits<float>::max(), ymin = xmin;
  float xmax = -xmin, ymax = -xmin;
  for (std::size_t k = 0; k < m; ++k) {
    const Eigen::Vector2f& a = table.hull[k];
    const Eigen::Vector2f& b = table.hull[(k + 1) % m];
    xmin = std::min(xmin, a.x());
    xmax = std::max(xmax, a.x());
    ymin = std::min(ymin, a.y());
    ymax = std::max(ymax, a.y());
    Eigen::Vector2f d = b - a;
    const float len = d.norm();
    if (len <= 0) continue;
    d /= len;
    // Counter-clockwise hull: the interior is to the left, normal (-dy, dx).
    edges.push_back({-d.y(), d.x(), -(-d.y() * a.x() + d.x() * a.y())});
  }
  auto inside = [&](float x, float y) {
    for (const auto& e : edges)
      if (e.nx * x + e.ny * y + e.c < -hull_margin_) return false;
    return true;
  };
  // A grid of 1 cm cells over the hull answers most points with one look-up: cells wholly
  // inside or outside the (margin-grown) outline; only cells on the outline get the exact test.
  const float cell = 0.01f;
  xmin -= hull_margin_ + cell;
  ymin -= hull_margin_ + cell;
  xmax += hull_margin_ + cell;
  ymax += hull_margin_ + cell;
  const int gw = std::max(1, static_cast<int>(std::ceil((xmax - xmin) / cell)));
  const int gh = std::max(1, static_cast<int>(std::ceil((ymax - ymin) / cell)));
  const bool use_grid = static_cast<long>(gw) * gh <= 4000000L;  // tables, not continents
  std::vector<std::uint8_t> grid;                                // 0 outside, 1 inside, 2 check
  if (use_grid) {
    grid.assign(static_cast<std::size_t>(gw) * gh, 0);
    const float half_diag = cell * 0.70711f;
    for (int gy = 0; gy < gh; ++gy) {
      for (int gx = 0; gx < gw; ++gx) {
        const float cx = xmin + (gx + 0.5f) * cell, cy = ymin + (gy + 0.5f) * cell;
        float dmin = std::numeric_limits<float>::max();
        for (const auto& e : edges) dmin = std::min(dmin, e.nx * cx + e.ny * cy + e.c + hull_margin_);
        grid[static_cast<std::size_t>(gy) * gw + gx] = dmin > half_diag ? 1 : (dmin < -half_diag ? 0 : 2);
      }
    }
  }
  const float nx = table.normal.x(), ny = table.normal.y(), nz = table.normal.z();
  const float off = table.offset;
  out.reserve(candidates.size() / 4);
  for (const auto i : candidates) {
    const auto& p = cloud[i];
    const float h = nx * p.x + ny * p.y + nz * p.z + off;
    if (h < min_height_ || h > max_height_) continue;
    if (use_grid) {
      const int gx = static_cast<int>((p.x - xmin) / cell), gy = static_cast<int>((p.y - ymin) / cell);
      if (gx < 0 || gy < 0 || gx >= gw || gy >= gh) continue;
      const std::uint8_t g = grid[static_cast<std::size_t>(gy) * gw + gx];
      if (g == 0 || (g == 2 && !inside(p.x, p.y))) continue;
    } else if (!inside(p.x, p.y)) {
      continue;
    }
    out.push_back(i);
  }
  return out;
}

}  // namespace perception
}  // namespace iropro
