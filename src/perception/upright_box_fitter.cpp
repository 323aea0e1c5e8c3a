#include "iropro/perception/upright_box_fitter.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace iropro {
namespace perception {

namespace {

constexpr float kRestingQuantile = 0.02f;
constexpr std::size_t kOrientationPoints = 2000;
constexpr double kSliverWidth = 0.02;  // narrower footprints are parts of hidden objects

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

DetectedObject UprightBoxFitter::fit(const Cloud& cloud, const pcl::Indices& indices, const TableModel& table) const {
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

namespace {

// Corners of an upright box's footprint.
std::vector<Eigen::Vector2f> corners(const UprightBox& b) {
  const float c = static_cast<float>(std::cos(b.yaw)), s = static_cast<float>(std::sin(b.yaw));
  const Eigen::Vector2f u(c, s), v(-s, c), m(static_cast<float>(b.cx), static_cast<float>(b.cy));
  const float hx = static_cast<float>(b.sx) * 0.5f, hy = static_cast<float>(b.sy) * 0.5f;
  return {m + hx * u + hy * v, m - hx * u + hy * v, m - hx * u - hy * v, m + hx * u - hy * v};
}

// Distance between two footprints (0 when they overlap): the nearest corner of one to the
// other rectangle, both ways.
float footprintGap(const UprightBox& a, const UprightBox& b) {
  if (footprintOverlap(a, b) > 0) return 0.0f;
  auto outside = [](const UprightBox& box, const Eigen::Vector2f& p) {
    const float c = static_cast<float>(std::cos(box.yaw)), s = static_cast<float>(std::sin(box.yaw));
    const Eigen::Vector2f d = p - Eigen::Vector2f(static_cast<float>(box.cx), static_cast<float>(box.cy));
    const float du = std::fabs(c * d.x() + s * d.y()) - static_cast<float>(box.sx) * 0.5f;
    const float dv = std::fabs(-s * d.x() + c * d.y()) - static_cast<float>(box.sy) * 0.5f;
    return Eigen::Vector2f(std::max(du, 0.0f), std::max(dv, 0.0f)).norm();
  };
  float gap = std::numeric_limits<float>::max();
  for (const auto& p : corners(a)) gap = std::min(gap, outside(b, p));
  for (const auto& p : corners(b)) gap = std::min(gap, outside(a, p));
  return gap;
}

// A supporter seen only in part (the object on it hides its top) reaches at least under that
// object: along each of its axes where the upper footprint sticks out on one side only, and
// the supporter shows only a sliver of it, its extent grows to cover the upper one.
void growUnder(DetectedObject& lower, const UprightBox& upper, float tolerance) {
  UprightBox& b = lower.box;
  const float c = static_cast<float>(std::cos(b.yaw)), s = static_cast<float>(std::sin(b.yaw));
  const Eigen::Vector2f axis[2] = {Eigen::Vector2f(c, s), Eigen::Vector2f(-s, c)};
  const Eigen::Vector2f centre(static_cast<float>(b.cx), static_cast<float>(b.cy));
  const auto up = corners(upper);
  Eigen::Vector2f shift = Eigen::Vector2f::Zero();
  for (int a = 0; a < 2; ++a) {
    const float half = static_cast<float>(a == 0 ? b.sx : b.sy) * 0.5f;
    float lo = std::numeric_limits<float>::max(), hi = -lo;
    for (const auto& p : up) {
      const float t = axis[a].dot(p - centre);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    // Only a supporter seen as a sliver (under half the upper's extent) is taken to be hidden;
    // one seen wide is seen whole, and the upper one overhangs it.
    if (2.0f * half >= 0.5f * (hi - lo)) continue;
    const bool out_low = lo<-half - tolerance, out_high = hi> half + tolerance;
    if (out_low == out_high) continue;  // inside, or overhanging both sides
    const float new_lo = out_low ? lo : -half, new_hi = out_high ? hi : half;
    (a == 0 ? b.sx : b.sy) = new_hi - new_lo;
    shift += axis[a] * (0.5f * (new_lo + new_hi));
  }
  b.cx += shift.x();
  b.cy += shift.y();
}

}  // namespace

bool FreeSpaceUnderTest::seesUnder(const Cloud& cloud, const DetectedObject& object, const TableModel& table) const {
  if (!cloud.isOrganized() || object.indices.empty() || object.bottom_height <= 0.0f) return false;
  const int width = static_cast<int>(cloud.width), height = static_cast<int>(cloud.height);
  std::vector<pcl::index_t> own(object.indices.begin(), object.indices.end());
  std::sort(own.begin(), own.end());
  auto mine = [&](pcl::index_t i) { return std::binary_search(own.begin(), own.end(), i); };
  const UprightBox& b = object.box;
  const float c = static_cast<float>(std::cos(b.yaw)), s = static_cast<float>(std::sin(b.yaw));
  auto insideFootprint = [&](const PointT& q) {
    const float dx = q.x - static_cast<float>(b.cx), dy = q.y - static_cast<float>(b.cy);
    return std::fabs(c * dx + s * dy) < static_cast<float>(b.sx) * 0.5f - 0.003f &&
           std::fabs(-s * dx + c * dy) < static_cast<float>(b.sy) * 0.5f - 0.003f;
  };
  const float foot = object.bottom_height;
  int boundary = 0, free = 0;
  const int du[4] = {0, 0, 1, -1}, dv[4] = {1, -1, 0, 0};
  for (const auto i : object.indices) {
    const auto& p = cloud[i];
    if (table.heightOf(p.getVector3fMap()) > foot + 0.01f) continue;
    ++boundary;
    const int u = static_cast<int>(i) % width, v = static_cast<int>(i) / width;
    bool seen = false;
    for (int d = 0; d < 4 && !seen; ++d) {
      for (int step = 1; step <= pixels_; ++step) {
        const int uu = u + du[d] * step, vv = v + dv[d] * step;
        if (uu < 0 || vv < 0 || uu >= width || vv >= height) break;
        const pcl::index_t j = static_cast<pcl::index_t>(vv * width + uu);
        if (mine(j)) continue;
        const auto& q = cloud[j];
        if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) break;
        seen = table.heightOf(q.getVector3fMap()) < foot - 0.01f && insideFootprint(q);
        break;
      }
    }
    free += seen;
  }
  return free >= 3 && free * 20 >= boundary;
}

void SupportResolver::resolve(std::vector<DetectedObject>& objects, const TableModel& table,
                              const std::vector<bool>* seen_under) const {
  // Lowest first, so a supporter's own bottom is settled before anything rests on it.
  std::vector<std::size_t> order(objects.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return objects[a].bottom_height < objects[b].bottom_height; });
  for (const std::size_t k : order) {
    DetectedObject& upper = objects[k];
    if (!upper.type.empty() && upper.type != "unknown") continue;  // read with its model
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
      // Under its footprint; or right beside it with its top where the upper one's foot is,
      // when one of the two is a sliver, i.e. mostly hidden (a cube whose top a roof hides but
      // for a strip). Two objects of normal depth side by side are more likely one in front
      // of the other, both on the table.
      // (Of the smaller footprint: a pillar under a wide box is wholly under it.) Where the
      // lower top is just at the upper foot, a small overlap will do: a box lying across the
      // edge of another.
      const double smaller = std::min(area, lower.box.sx * lower.box.sy);
      const double overlap = footprintOverlap(upper.box, lower.box);
      const bool in_contact = std::fabs(lower.top_height - upper.bottom_height) <= contact_;
      const bool under =
          smaller > 0 && (overlap >= min_overlap_ * smaller || (in_contact && overlap >= 0.05 * smaller));
      const bool floating = seen_under && k < seen_under->size() && (*seen_under)[k];
      const bool sliver = floating || std::min(std::min(lower.box.sx, lower.box.sy),
                                               std::min(upper.box.sx, upper.box.sy)) < kSliverWidth;
      const bool touching = sliver && in_contact && footprintGap(upper.box, lower.box) <= contact_;
      if (!under && !touching) continue;
      if (lower.top_height > best_top) {
        best = static_cast<int>(j);
        best_top = lower.top_height;
      }
    }
    const float bottom = best >= 0 ? best_top : 0.0f;
    upper.supported_by = best;
    upper.bottom_height = bottom;
    const double surface = table.surfaceZ(static_cast<float>(upper.box.cx), static_cast<float>(upper.box.cy));
    upper.box.cz = surface + 0.5 * (upper.top_height + bottom);
    upper.box.sz = upper.top_height - bottom;
  }
  for (const auto& upper : objects) {
    if (!grow_hidden_ || upper.supported_by < 0) continue;
    DetectedObject& lower = objects[upper.supported_by];
    if (!lower.type.empty() && lower.type != "unknown") continue;  // already the model's size
    growUnder(lower, upper.box, 0.005f);
    lower.box.cz = table.surfaceZ(static_cast<float>(lower.box.cx), static_cast<float>(lower.box.cy)) +
                   0.5 * (lower.top_height + lower.bottom_height);
  }
}

}  // namespace perception
}  // namespace iropro
