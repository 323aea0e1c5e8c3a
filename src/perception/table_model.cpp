#include "iropro/perception/table_model.h"

#include <cmath>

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
  // side of every edge, which costs a few multiply-adds per edge and no allocation.
  struct Edge { float nx, ny, c; };
  std::vector<Edge> edges;
  const std::size_t m = table.hull.size();
  edges.reserve(m);
  for (std::size_t k = 0; k < m; ++k) {
    const Eigen::Vector2f& a = table.hull[k];
    const Eigen::Vector2f& b = table.hull[(k + 1) % m];
    Eigen::Vector2f d = b - a;
    const float len = d.norm();
    if (len <= 0) continue;
    d /= len;
    // Counter-clockwise hull: the interior is to the left, normal (-dy, dx).
    edges.push_back({-d.y(), d.x(), -(-d.y() * a.x() + d.x() * a.y())});
  }
  const float nx = table.normal.x(), ny = table.normal.y(), nz = table.normal.z();
  const float off = table.offset;
  out.reserve(candidates.size() / 4);
  for (const auto i : candidates) {
    const auto& p = cloud[i];
    const float h = nx * p.x + ny * p.y + nz * p.z + off;
    if (h < min_height_ || h > max_height_) continue;
    bool inside = true;
    for (const auto& e : edges) {
      if (e.nx * p.x + e.ny * p.y + e.c < -hull_margin_) {
        inside = false;
        break;
      }
    }
    if (inside) out.push_back(i);
  }
  return out;
}

}  // namespace perception
}  // namespace iropro
