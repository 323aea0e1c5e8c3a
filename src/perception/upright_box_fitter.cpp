#include "iropro/perception/upright_box_fitter.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace iropro {
namespace perception {

namespace {

constexpr float kRestingQuantile = 0.02f;
constexpr std::size_t kOrientationPoints = 2000;

// The k-th smallest and k-th largest of `values` (k = trim * n), reordering them.
std::pair<float, float> trimmedRange(std::vector<float>& values, float trim) {
  const std::size_t n = values.size();
  if (n == 0) return {0.0f, 0.0f};
  const std::size_t k = std::min(n - 1, static_cast<std::size_t>(trim * static_cast<float>(n)));
  if (k == 0) {
    const auto mm = std::minmax_element(values.begin(), values.end());
    return {*mm.first, *mm.second};
  }
  std::nth_element(values.begin(), values.begin() + k, values.end());
  const float lo = values[k];
  std::nth_element(values.begin(), values.begin() + (n - 1 - k), values.end());
  return {lo, values[n - 1 - k]};
}

cv::RotatedRect toRect(const UprightBox& b) {
  return cv::RotatedRect(cv::Point2f(static_cast<float>(b.cx), static_cast<float>(b.cy)),
                         cv::Size2f(static_cast<float>(b.sx), static_cast<float>(b.sy)),
                         static_cast<float>(b.yaw * 180.0 / M_PI));
}

}  // namespace

double footprintOverlap(const UprightBox& a, const UprightBox& b) {
  std::vector<cv::Point2f> region;
  const int kind = cv::rotatedRectangleIntersection(toRect(a), toRect(b), region);
  if (kind == cv::INTERSECT_NONE || region.size() < 3) return 0.0;
  std::vector<cv::Point2f> hull;
  cv::convexHull(region, hull);
  return cv::contourArea(hull);
}

DetectedObject UprightBoxFitter::fit(const Cloud& cloud, const pcl::Indices& indices,
                                     const TableModel& table) const {
  DetectedObject obj;
  obj.indices = indices;
  const std::size_t n = indices.size();
  if (n == 0) return obj;

  std::vector<cv::Point2f> footprint;
  footprint.reserve(n);
  std::vector<float> heights;
  heights.reserve(n);
  double r = 0, g = 0, b = 0;
  for (const auto i : indices) {
    const auto& p = cloud[i];
    footprint.emplace_back(p.x, p.y);
    heights.push_back(table.heightOf(p.getVector3fMap()));
    r += p.r;
    g += p.g;
    b += p.b;
  }
  // The rectangle's orientation from OpenCV, on at most a few thousand evenly spaced points
  // (the orientation of 20k points is as well defined by 2k, at a tenth of the cost); its
  // extents again from every point along those axes, so the trim (if any) applies to them.
  std::vector<cv::Point2f> thinned;
  const std::size_t step = n > kOrientationPoints ? n / kOrientationPoints : 1;
  if (step > 1) {
    thinned.reserve(n / step + 1);
    for (std::size_t k = 0; k < n; k += step) thinned.push_back(footprint[k]);
  }
  const cv::RotatedRect rect = cv::minAreaRect(step > 1 ? thinned : footprint);
  const double yaw = rect.angle * M_PI / 180.0;
  const float ux = static_cast<float>(std::cos(yaw)), uy = static_cast<float>(std::sin(yaw));
  std::vector<float> along, across;
  along.reserve(n);
  across.reserve(n);
  for (const auto& q : footprint) {
    along.push_back(ux * q.x + uy * q.y);
    across.push_back(-uy * q.x + ux * q.y);
  }
  const auto ra = trimmedRange(along, trim_);
  const auto rc = trimmedRange(across, trim_);
  // Where the object rests is judged from its lowest few percent, not its single lowest
  // point: a handful of stray points from the object below must not put it on the table.
  std::vector<float> low = heights;
  const auto rb = trimmedRange(low, std::max(trim_, kRestingQuantile));
  const auto rh = trimmedRange(heights, trim_);
  const float ca = 0.5f * (ra.first + ra.second), cc = 0.5f * (rc.first + rc.second);

  UprightBox box;
  box.cx = ux * ca - uy * cc;
  box.cy = uy * ca + ux * cc;
  box.sx = ra.second - ra.first;
  box.sy = rc.second - rc.first;
  box.yaw = yaw;
  obj.top_height = rh.second;
  obj.bottom_height = rb.first < snap_ ? 0.0f : rb.first;
  const double surface = table.surfaceZ(static_cast<float>(box.cx), static_cast<float>(box.cy));
  box.cz = surface + 0.5 * (obj.top_height + obj.bottom_height);
  box.sz = obj.top_height - obj.bottom_height;
  obj.box = canonicalize(box);
  if (use_color_) {
    obj.has_color = true;
    obj.r = static_cast<float>(r / n / 255.0);
    obj.g = static_cast<float>(g / n / 255.0);
    obj.b = static_cast<float>(b / n / 255.0);
  }
  return obj;
}

void SupportResolver::resolve(std::vector<DetectedObject>& objects, const TableModel& table) const {
  // Lowest first, so a supporter's own bottom is settled before anything rests on it.
  std::vector<std::size_t> order(objects.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return objects[a].bottom_height < objects[b].bottom_height;
  });
  for (const std::size_t k : order) {
    DetectedObject& upper = objects[k];
    upper.supported_by = -1;
    if (upper.bottom_height <= 0.0f) continue;  // already on the table
    const double area = upper.box.sx * upper.box.sy;
    int best = -1;
    float best_top = -1.0f;
    for (std::size_t j = 0; j < objects.size(); ++j) {
      if (j == k) continue;
      const DetectedObject& lower = objects[j];
      if (lower.top_height > upper.bottom_height + contact_) continue;
      if (lower.top_height >= upper.top_height) continue;
      if (area <= 0 || footprintOverlap(upper.box, lower.box) < min_overlap_ * area) continue;
      if (lower.top_height > best_top) {
        best = static_cast<int>(j);
        best_top = lower.top_height;
      }
    }
    const float bottom = best >= 0 ? best_top : 0.0f;
    upper.supported_by = best;
    upper.bottom_height = bottom;
    const double surface =
        table.surfaceZ(static_cast<float>(upper.box.cx), static_cast<float>(upper.box.cy));
    upper.box.cz = surface + 0.5 * (upper.top_height + bottom);
    upper.box.sz = upper.top_height - bottom;
  }
}

}  // namespace perception
}  // namespace iropro
