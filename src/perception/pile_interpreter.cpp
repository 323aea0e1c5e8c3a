#include "iropro/perception/pile_interpreter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <numeric>
#include <queue>
#include <sstream>
#include <unordered_map>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include "iropro/perception/surface_patches.h"

namespace iropro {
namespace perception {

namespace {

constexpr float kTopBand = 0.008f;            // a pile's top region: this far below its highest point
constexpr float kRidgeBand = 0.003f;          // a ridge: the points this close to the top
constexpr float kHorizontalCos = 0.94f;       // normals within 20 deg of up: a horizontal face
constexpr float kFaceCos = 0.8f;              // a side face across an axis: normal within 37 deg of it
constexpr float kTopOfBand = 0.006f;          // a horizontal surface this close to a band's top is it
constexpr float kBoundary = 0.002f;           // walls this close to a contact belong to neither object
constexpr float kSeedGrow = 0.015f;           // a band's points start under the object above, grown
constexpr float kOwnGrow = 0.008f;            // an object's points: in its footprint grown by this
constexpr float kHiddenCost = 0.3f;           // a band that shows nothing costs this many tolerances
constexpr float kPriorMargin = 0.004f;        // readings this close in cost: the prior chooses
constexpr int kMaxLayers = 4;                 // objects under a pile's top object, at most
constexpr int kMaxColumns = 64;               // tops tried in one pile, at most
constexpr float kEave = 0.5f;                 // a gable's walls: this part of its height
constexpr float kGrazing = 0.25f;             // a wall seen at a smaller cosine tells nothing
constexpr float kCell = 0.02f;                // grid cell for finding points in a footprint
constexpr float kContradictionScale = 0.04f;  // all of a placement's surface contradicted: 4 cm

std::string cm(float metres) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", metres * 100.0f);
  return buf;
}

float wrapAngle(float a) { return std::atan2(std::sin(a), std::cos(a)); }

struct Pt {
  pcl::index_t index = 0;
  int u = 0, v = 0;
  Eigen::Vector3f p = Eigen::Vector3f::Zero();
  float h = 0;  // above the table
  Eigen::Vector3f n = Eigen::Vector3f::UnitZ();
  bool has_normal = false;
  bool interior = false;  // the normal is from neighbours on both sides (not at an edge)
  bool horizontal = false;
  float spacing = 0.002f;  // metres between neighbouring pixels at this range
  Eigen::Vector3f chroma = Eigen::Vector3f::Constant(1.0f / 3.0f);
  float brightness = 0;
};

// A model's footprint placed in base: centre, yaw of the model's x axis, extents.
struct Footprint {
  Eigen::Vector2f c = Eigen::Vector2f::Zero();
  float yaw = 0, sx = 0, sy = 0;
  Eigen::Vector2f u() const { return {std::cos(yaw), std::sin(yaw)}; }
  Eigen::Vector2f v() const { return {-std::sin(yaw), std::cos(yaw)}; }
  bool contains(const Eigen::Vector2f& q, float grow) const {
    const Eigen::Vector2f d = q - c;
    return std::fabs(d.dot(u())) <= 0.5f * sx + grow && std::fabs(d.dot(v())) <= 0.5f * sy + grow;
  }
  UprightBox box() const {
    UprightBox b;
    b.cx = c.x();
    b.cy = c.y();
    b.sx = sx;
    b.sy = sy;
    b.yaw = yaw;
    return b;
  }
};

// Overlap area of two footprints, by sampling the smaller one (exact enough for a ratio).
float overlapFraction(const Footprint& a, const Footprint& b) {
  const Footprint& s = a.sx * a.sy <= b.sx * b.sy ? a : b;
  const Footprint& l = &s == &a ? b : a;
  int in = 0, total = 0;
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) {
      const Eigen::Vector2f q =
          s.c + s.u() * (s.sx * ((i + 0.5f) / 9.0f - 0.5f)) + s.v() * (s.sy * ((j + 0.5f) / 9.0f - 0.5f));
      in += l.contains(q, 0.0f);
      ++total;
    }
  return static_cast<float>(in) / static_cast<float>(total);
}

struct Placement {
  Footprint fp;
  float err = std::numeric_limits<float>::max();
  bool hidden = false;
  float seen_u = 0, seen_v = 0;  // extents seen along the model's x and y
};

struct Layer {
  int model = -1;  // -1: not explained
  Footprint fp;
  float bottom = 0, top = 0;
  float err = 0;
  bool hidden = false;
  float seen_u = 0, seen_v = 0;
  std::vector<int> pts;  // indices into the frame's points
};

struct Reading {  // one stack under a top object: its layers, bottom first
  std::vector<int> models;
  std::vector<Layer> layers;
  float cost = std::numeric_limits<float>::max();
  bool valid = false;
  std::string why_not;
};

}  // namespace

bool parseObjectModels(const std::string& text, std::vector<ObjectModel>* models, std::string* error) {
  models->clear();
  std::stringstream all(text);
  std::string entry;
  int k = 0;
  auto fail = [&](const std::string& what) {
    if (error) *error = "object_models: entry " + std::to_string(k) + " ('" + entry + "'): " + what;
    models->clear();
    return false;
  };
  while (std::getline(all, entry, ';')) {
    ++k;
    std::stringstream in(entry);
    ObjectModel m;
    if (!(in >> m.name)) continue;  // an empty entry (a trailing ';')
    if (!(in >> m.sx >> m.sy >> m.sz)) return fail("expected NAME SX SY SZ [box|gable] (metres)");
    std::string shape, extra;
    if (in >> shape) {
      if (shape == "gable") {
        m.gable = true;
      } else if (shape != "box") {
        return fail("the shape must be box or gable, not '" + shape + "'");
      }
    }
    if (in >> extra) return fail("unexpected '" + extra + "' after the shape");
    if (!(m.sx > 0.005f && m.sy > 0.005f && m.sz > 0.005f && m.sx < 1.0f && m.sy < 1.0f && m.sz < 1.0f))
      return fail("sizes must be between 0.005 and 1 m");
    for (const auto& o : *models)
      if (o.name == m.name) return fail("the name '" + m.name + "' is used twice");
    models->push_back(m);
  }
  return true;
}

std::string PileInterpreter::unknownNote(const UprightBox& box) const {
  const float a = static_cast<float>(std::min(box.sx, box.sy)), b = static_cast<float>(std::max(box.sx, box.sy)),
              h = static_cast<float>(box.sz);
  std::string out = cm(a) + " x " + cm(b) + " x " + cm(h) + " cm";
  if (models_.empty()) return out + ": no object types are known";
  float best = std::numeric_limits<float>::max();
  const ObjectModel* nearest = nullptr;
  for (const auto& m : models_) {
    const float ma = std::min(m.sx, m.sy), mb = std::max(m.sx, m.sy);
    const float e = std::max({std::fabs(a - ma), std::fabs(b - mb), std::fabs(h - m.sz)});
    if (e < best) {
      best = e;
      nearest = &m;
    }
  }
  return out + ": fits no type (nearest: " + nearest->name + " " + cm(std::min(nearest->sx, nearest->sy)) + " x " +
         cm(std::max(nearest->sx, nearest->sy)) + " x " + cm(nearest->sz) + " cm, " + cm(best) + " cm off)";
}

namespace {

// Everything one interpretation needs about the candidate points, built once per frame.
class Frame {
 public:
  Frame(const Cloud& cloud, const pcl::Indices& points, const TableModel& table, const Eigen::Vector3f& viewpoint,
        float connect, float connect_pixels)
      : cloud_(cloud),
        width_(static_cast<int>(cloud.width)),
        height_(static_cast<int>(cloud.height)),
        viewpoint_(viewpoint),
        connect_(connect),
        connect_pixels_(connect_pixels) {
    slot_.assign(static_cast<std::size_t>(width_) * height_, -1);
    pts.resize(points.size());
    for (std::size_t k = 0; k < points.size(); ++k) {
      Pt& q = pts[k];
      q.index = points[k];
      q.u = static_cast<int>(points[k]) % width_;
      q.v = static_cast<int>(points[k]) / width_;
      const auto& c = cloud[points[k]];
      q.p = c.getVector3fMap();
      q.h = table.heightOf(q.p);
      const float sum = static_cast<float>(c.r) + c.g + c.b;
      if (sum > 0) q.chroma = Eigen::Vector3f(c.r, c.g, c.b) / sum;
      q.brightness = sum / (3.0f * 255.0f);
      slot_[points[k]] = static_cast<int>(k);
    }
    theta_ = angularSpacing();
    for (auto& q : pts) q.spacing = (q.p - viewpoint_).norm() * theta_;
    for (auto& q : pts) normalOf(q, 1, table);
    fitProjection(cloud.sensor_orientation_);
  }

  std::vector<Pt> pts;
  const Eigen::Vector3f& viewpoint() const { return viewpoint_; }
  bool canProject() const { return projects_; }

  // What the camera shows where a surface point would be: 1 it is hidden (something nearer is
  // there), 0 it is consistent (about that far), -1 it is contradicted (the camera sees past
  // it), 2 unknown (outside the image, no return).
  int look(const Eigen::Vector3f& x) const {
    const Eigen::Vector3f c = camera_rotation_.transpose() * (x - viewpoint_);
    if (c.z() <= 0.05f) return 2;
    const int u = static_cast<int>(std::lround(fx_ * c.x() / c.z() + cx_));
    const int v = static_cast<int>(std::lround(fy_ * c.y() / c.z() + cy_));
    if (u < 0 || v < 0 || u >= width_ || v >= height_) return 2;
    const auto& q = cloud_[static_cast<std::size_t>(v) * width_ + u];
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) return 2;
    const float seen = (q.getVector3fMap() - viewpoint_).norm(), want = (x - viewpoint_).norm();
    const float margin = 0.008f + 2.0f * want * theta_;
    if (seen < want - margin) return 1;
    if (seen > want + margin) return -1;
    return 0;
  }

  bool connected(int a, int b) const {
    const float d = (pts[a].p - pts[b].p).norm();
    return d <= connect_ + connect_pixels_ * std::max(pts[a].spacing, pts[b].spacing);
  }

  // The 4 image neighbours of a point that are candidate points on the same surface.
  template <typename F>
  void forNeighbours(int i, F&& f) const {
    static const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
    for (int d = 0; d < 4; ++d) {
      const int u = pts[i].u + du[d], v = pts[i].v + dv[d];
      if (u < 0 || v < 0 || u >= width_ || v >= height_) continue;
      const int j = slot_[static_cast<std::size_t>(v) * width_ + u];
      if (j >= 0 && connected(i, j)) f(j);
    }
  }

 private:
  // Radians between the rays of neighbouring pixels (the median over the candidates).
  float angularSpacing() const {
    std::vector<float> a;
    const std::size_t step = std::max<std::size_t>(1, pts.size() / 400);
    for (std::size_t k = 0; k < pts.size(); k += step) {
      const Pt& q = pts[k];
      if (q.u + 1 >= width_) continue;
      const auto& r = cloud_[static_cast<std::size_t>(q.v) * width_ + q.u + 1];
      if (!std::isfinite(r.x)) continue;
      const Eigen::Vector3f d1 = (q.p - viewpoint_).normalized(), d2 = (r.getVector3fMap() - viewpoint_).normalized();
      a.push_back(std::acos(std::min(1.0f, d1.dot(d2))));
    }
    if (a.empty()) return 1.0f / 525.0f * 640.0f / std::max(1, width_);
    std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
    return std::max(1e-4f, a[a.size() / 2]);
  }

  void normalOf(Pt& q, int s, const TableModel& table) const {
    auto at = [&](int u, int v, Eigen::Vector3f& out) {
      if (u < 0 || v < 0 || u >= width_ || v >= height_) return false;
      const auto& c = cloud_[static_cast<std::size_t>(v) * width_ + u];
      if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z)) return false;
      out = c.getVector3fMap();
      return (out - q.p).norm() <= s * (connect_ + connect_pixels_ * q.spacing);
    };
    Eigen::Vector3f l, r, up, dn;
    const bool hl = at(q.u - s, q.v, l), hr = at(q.u + s, q.v, r);
    const bool hu = at(q.u, q.v - s, up), hd = at(q.u, q.v + s, dn);
    if (!(hl || hr) || !(hu || hd)) return;
    const Eigen::Vector3f dx = (hr ? r : q.p) - (hl ? l : q.p);
    const Eigen::Vector3f dy = (hd ? dn : q.p) - (hu ? up : q.p);
    Eigen::Vector3f n = dx.cross(dy);
    const float len = n.norm();
    if (len <= 1e-12f) return;
    n /= len;
    if (n.dot(viewpoint_ - q.p) < 0) n = -n;
    q.n = n;
    q.has_normal = true;
    q.interior = hl && hr && hu && hd;
    q.horizontal = std::fabs(n.dot(table.normal)) >= kHorizontalCos;
  }

  // The pinhole that made the organized cloud: the sensor's axes (its orientation in the base
  // frame) are known; focal lengths and centre are fitted to the points' pixels. A poor fit (an
  // unknown sensor orientation) turns the visibility checks off.
  void fitProjection(const Eigen::Quaternionf& orientation) {
    camera_rotation_ = orientation.normalized().toRotationMatrix();
    Eigen::Matrix2d au = Eigen::Matrix2d::Zero(), av = Eigen::Matrix2d::Zero();
    Eigen::Vector2d bu = Eigen::Vector2d::Zero(), bv = Eigen::Vector2d::Zero();
    std::vector<Eigen::Vector4d> samples;
    const std::size_t step = std::max<std::size_t>(1, pts.size() / 500);
    for (std::size_t k = 0; k < pts.size(); k += step) {
      const Eigen::Vector3f c = camera_rotation_.transpose() * (pts[k].p - viewpoint_);
      if (c.z() <= 0.05f) continue;
      const double x = c.x() / c.z(), y = c.y() / c.z();
      au += Eigen::Vector2d(x, 1) * Eigen::Vector2d(x, 1).transpose();
      bu += Eigen::Vector2d(x, 1) * pts[k].u;
      av += Eigen::Vector2d(y, 1) * Eigen::Vector2d(y, 1).transpose();
      bv += Eigen::Vector2d(y, 1) * pts[k].v;
      samples.emplace_back(x, y, pts[k].u, pts[k].v);
    }
    if (samples.size() < 10 || std::fabs(au.determinant()) < 1e-12 || std::fabs(av.determinant()) < 1e-12) return;
    const Eigen::Vector2d su = au.ldlt().solve(bu), sv = av.ldlt().solve(bv);
    double err = 0;
    for (const auto& s : samples)
      err += std::pow(su(0) * s(0) + su(1) - s(2), 2) + std::pow(sv(0) * s(1) + sv(1) - s(3), 2);
    if (std::sqrt(err / samples.size()) > 1.0 || su(0) <= 0 || sv(0) <= 0) return;
    fx_ = static_cast<float>(su(0));
    cx_ = static_cast<float>(su(1));
    fy_ = static_cast<float>(sv(0));
    cy_ = static_cast<float>(sv(1));
    projects_ = true;
  }

  const Cloud& cloud_;
  int width_, height_;
  Eigen::Vector3f viewpoint_;
  Eigen::Matrix3f camera_rotation_ = Eigen::Matrix3f::Identity();
  float fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0;
  bool projects_ = false;
  float connect_, connect_pixels_;
  float theta_ = 0.002f;
  std::vector<int> slot_;
};

// Reads the piles of one frame (see the header).
class Reader {
 public:
  Reader(const Frame& frame, const std::vector<ObjectModel>& models, float height_tol, float footprint_tol,
         float color_threshold, std::size_t min_points, float snap, const std::vector<ExpectedObject>* prior,
         const TableModel& table)
      : f_(frame),
        models_(models),
        height_tol_(height_tol),
        footprint_tol_(footprint_tol),
        color_(color_threshold),
        min_points_(min_points),
        snap_(snap),
        prior_(prior),
        table_(table),
        avail_(frame.pts.size(), 0),
        skip_(frame.pts.size(), 0) {
    for (std::size_t i = 0; i < f_.pts.size(); ++i)
      grid_[key(cell(f_.pts[i].p.x()), cell(f_.pts[i].p.y()))].push_back(static_cast<int>(i));
    min_height_ = std::numeric_limits<float>::max();
    for (const auto& m : models_)
      if (!m.gable) min_height_ = std::min(min_height_, m.sz);
  }

  std::vector<DetectedObject> objects;
  std::vector<int> unexplained;

  void run() {
    const int n = static_cast<int>(f_.pts.size());
    std::vector<int> pile_of(n, -1);
    std::vector<std::vector<int>> piles;
    for (int s = 0; s < n; ++s) {
      if (pile_of[s] >= 0) continue;
      std::vector<int> pile;
      std::queue<int> todo;
      todo.push(s);
      pile_of[s] = static_cast<int>(piles.size());
      while (!todo.empty()) {
        const int i = todo.front();
        todo.pop();
        pile.push_back(i);
        f_.forNeighbours(i, [&](int j) {
          if (pile_of[j] < 0) {
            pile_of[j] = static_cast<int>(piles.size());
            todo.push(j);
          }
        });
      }
      piles.push_back(std::move(pile));
    }
    // Tallest first: a pile that hides part of one behind it claims what it owns first, and a
    // piece of an object seen apart (the end of a base beside the cube on it) is claimed by the
    // object it belongs to before it is read alone.
    std::vector<std::pair<float, int>> order;
    for (std::size_t k = 0; k < piles.size(); ++k) {
      float top = 0;
      for (const int i : piles[k]) top = std::max(top, f_.pts[i].h);
      order.emplace_back(-top, static_cast<int>(k));
    }
    std::sort(order.begin(), order.end());
    std::fill(avail_.begin(), avail_.end(), 1);
    for (const auto& o : order)
      if (piles[o.second].size() >= min_points_) readPile(piles[o.second]);
    // What is left: pieces lying within the objects read (the rims at their contacts, pixels
    // at their edges) join the object that holds them; others go to the generic grouping.
    std::vector<char> done(f_.pts.size(), 0);
    for (int s = 0; s < n; ++s) {
      if (!avail_[s] || done[s]) continue;
      std::vector<int> piece = grow(
          {s}, [](int) { return true; }, nullptr, false, true);
      for (const int i : piece) done[i] = 1;
      std::vector<int> owner(piece.size(), -1);
      int inside = 0;
      for (std::size_t m = 0; m < piece.size(); ++m) {
        owner[m] = holder(f_.pts[piece[m]]);
        inside += owner[m] >= 0;
      }
      if (piece.size() >= min_points_ && inside * 5 < static_cast<int>(piece.size()) * 4) {
        unexplained.insert(unexplained.end(), piece.begin(), piece.end());
        continue;
      }
      for (std::size_t m = 0; m < piece.size(); ++m) {
        if (owner[m] >= 0) objects[owner[m]].indices.push_back(f_.pts[piece[m]].index);
        else unexplained.push_back(piece[m]);
      }
    }
  }

 private:
  // The object read whose box (grown a little) holds a point, or -1.
  int holder(const Pt& q) const {
    for (std::size_t k = 0; k < objects.size(); ++k) {
      const DetectedObject& o = objects[k];
      Footprint fp;
      fp.c = Eigen::Vector2f(static_cast<float>(o.box.cx), static_cast<float>(o.box.cy));
      fp.yaw = static_cast<float>(o.box.yaw);
      fp.sx = static_cast<float>(o.box.sx);
      fp.sy = static_cast<float>(o.box.sy);
      if (fp.contains(q.p.head<2>(), kOwnGrow + q.spacing) && q.h <= o.top_height + kTopOfBand &&
          q.h >= o.bottom_height - kTopOfBand)
        return static_cast<int>(k);
    }
    return -1;
  }

  // Unclaimed points anywhere in the frame inside a footprint (grown) that pass `keep`.
  template <typename Keep>
  std::vector<int> inFootprint(const Footprint& fp, float grow_by, Keep&& keep) const {
    std::vector<int> out;
    const float r = 0.5f * std::hypot(fp.sx, fp.sy) + grow_by;
    const int c0 = cell(fp.c.x() - r), c1 = cell(fp.c.x() + r);
    const int r0 = cell(fp.c.y() - r), r1 = cell(fp.c.y() + r);
    for (int cx = c0; cx <= c1; ++cx)
      for (int cy = r0; cy <= r1; ++cy) {
        const auto it = grid_.find(key(cx, cy));
        if (it == grid_.end()) continue;
        for (const int i : it->second)
          if (avail_[i] && keep(i) && fp.contains(f_.pts[i].p.head<2>(), grow_by + f_.pts[i].spacing)) out.push_back(i);
      }
    return out;
  }
  static int cell(float x) { return static_cast<int>(std::floor(x / kCell)); }
  static long long key(int cx, int cy) { return (static_cast<long long>(cx) << 32) ^ static_cast<unsigned int>(cy); }

  // ---- one pile -------------------------------------------------------------------------------
  void readPile(const std::vector<int>& pile) {
    pile_ = &pile;
    for (int column = 0; column < kMaxColumns; ++column) {
      int seed = -1;
      for (const int i : pile) {
        if (!avail_[i] || skip_[i] || (seed >= 0 && f_.pts[i].h <= f_.pts[seed].h)) continue;
        int around = 0;
        f_.forNeighbours(i, [&](int j) { around += avail_[j] && !skip_[j]; });
        if (around >= 2) seed = i;
      }
      if (seed < 0) break;
      const float top = f_.pts[seed].h;
      std::vector<int> region = grow({seed}, [&](int j) { return f_.pts[j].h >= top - kTopBand; });
      int held = 0;
      for (const int i : region) held += holder(f_.pts[i]) >= 0;
      if (held * 5 >= static_cast<int>(region.size()) * 3) {
        // a part of an object read already (a strip of its top beside what stands on it)
        for (const int i : region) skip_[i] = 1;
        continue;
      }
      if (region.size() < 3 || !readColumn(region, top)) {
        // Nothing known stands here: what hangs together with this top is not read again
        // (other objects may still claim it; else it goes to the generic grouping).
        for (const int i : grow({seed}, [](int) { return true; })) skip_[i] = 1;
      }
    }
  }

  // Region growing over available points that pass `keep`, from `seeds`.
  template <typename Keep>
  std::vector<int> grow(const std::vector<int>& seeds, Keep&& keep, const std::vector<char>* taken = nullptr,
                        bool colour = false, bool skipped_too = false) const {
    std::vector<int> out;
    std::vector<char>& mark = mark_;
    mark.assign(f_.pts.size(), 0);
    std::queue<int> todo;
    for (const int s : seeds) {
      if (!avail_[s] || (skip_[s] && !skipped_too) || mark[s] || (taken && (*taken)[s]) || !keep(s)) continue;
      mark[s] = 1;
      todo.push(s);
    }
    while (!todo.empty()) {
      const int i = todo.front();
      todo.pop();
      out.push_back(i);
      f_.forNeighbours(i, [&](int j) {
        if (mark[j] || !avail_[j] || (skip_[j] && !skipped_too) || (taken && (*taken)[j]) || !keep(j)) return;
        if (colour && color_ > 0 &&
            chromaDistance(f_.pts[i].chroma, f_.pts[i].brightness, f_.pts[j].chroma, f_.pts[j].brightness) > color_)
          return;
        if (concave(i, j)) return;
        mark[j] = 1;
        todo.push(j);
      });
    }
    return out;
  }

  // Two neighbouring points on faces meeting at a concave crease (two objects side by side).
  bool concave(int i, int j) const {
    const Pt &a = f_.pts[i], &b = f_.pts[j];
    if (!a.has_normal || !b.has_normal || a.n.dot(b.n) > kHorizontalCos) return false;
    return (a.n - b.n).dot(a.p - b.p) < -0.002f * (a.p - b.p).norm();
  }

  // ---- one column: the top object and what carries it ------------------------------------
  struct TopFit {
    int model;
    Placement place;
    std::string seen;
  };

  bool readColumn(const std::vector<int>& region, float top) {
    std::vector<TopFit> tops = fitTops(region, top);
    if (tops.empty()) return false;
    const std::vector<int> expected = expectedStack(tops.front().place.fp);
    // The prior picks among tops that fit about equally well.
    if (!expected.empty()) {
      for (std::size_t k = 1; k < tops.size(); ++k)
        if (tops[k].model == expected.back() && tops[k].place.err <= tops.front().place.err + kPriorMargin)
          std::swap(tops[0], tops[k]);
    }
    for (const TopFit& t : tops) {
      const ObjectModel& m = models_[t.model];
      const float bottom = top - m.sz;
      Layer object;
      object.model = t.model;
      object.fp = t.place.fp;
      object.top = top;
      object.bottom = bottom;
      object.err = t.place.err;
      object.seen_u = t.place.seen_u;
      object.seen_v = t.place.seen_v;
      // A top floating above any possible stack, or sunk into the table, is not this model.
      if (bottom < -height_tol_) continue;
      // Its points: inside its footprint, from its foot up, but not the top of what carries it.
      object.pts = inFootprint(object.fp, kOwnGrow, [&](int i) {
        const Pt& q = f_.pts[i];
        if (q.h < bottom - 0.002f || q.h > object.top + 0.01f) return false;
        return !(q.horizontal && q.h < bottom + kTopOfBand && bottom > 0.01f);
      });
      Reading best;
      std::string prior_note;
      if (bottom >= min_height_ - height_tol_) {
        std::vector<Reading> readings = readingsUnder(object);
        best = choose(readings, expected, &prior_note);
        if (!best.valid && bottom > snap_) {
          if (&t != &tops.back()) continue;  // another top reading may carry
        }
      } else if (!expected.empty() && expected.size() > 1) {
        prior_note = "; the robot expected something under it, but it stands on the table";
      }
      emit(object, t.seen, best, bottom, prior_note, expected);
      return true;
    }
    return false;
  }

  // Top readings within tolerance, best first: a flat top of a box model, or a ridge.
  std::vector<TopFit> fitTops(const std::vector<int>& region, float top) const {
    std::vector<TopFit> out;
    std::vector<cv::Point2f> xy, crest_xy;
    std::vector<int> crest;    // the highest points: a whole flat top, or a ridge line
    std::vector<float> tilts;  // how far the normals below the crest lean from up
    float spacing = 0;
    for (const int i : region) {
      const Pt& q = f_.pts[i];
      xy.emplace_back(q.p.x(), q.p.y());
      spacing += q.spacing;
      if (q.h >= top - kRidgeBand) {
        crest.push_back(i);
        crest_xy.emplace_back(q.p.x(), q.p.y());
      } else if (q.has_normal && q.interior) {
        tilts.push_back(std::acos(std::min(1.0f, std::fabs(q.n.dot(table_.normal)))));
      }
    }
    spacing /= static_cast<float>(region.size());
    const cv::RotatedRect crest_rect = cv::minAreaRect(crest_xy);
    const float crest_width = std::min(crest_rect.size.width, crest_rect.size.height);
    float tilt = 0.5f * static_cast<float>(M_PI);
    if (!tilts.empty()) {
      std::nth_element(tilts.begin(), tilts.begin() + tilts.size() / 2, tilts.end());
      tilt = tilts[tilts.size() / 2];
    }
    // A ridge: a crest no wider than a few pixels, with slopes (not walls) under it.
    const bool ridge =
        crest_width <= std::max(0.015f, 3.0f * spacing) && tilts.size() >= 4 && tilt > 0.5f && tilt < 1.2f;
    const cv::RotatedRect rect = cv::minAreaRect(xy);
    for (std::size_t k = 0; k < models_.size(); ++k) {
      const ObjectModel& m = models_[k];
      TopFit fit{static_cast<int>(k), Placement(), ""};
      if (!m.gable) {
        if (ridge) continue;
        // The top face and the upper rims of the walls seen: the outline of the footprint,
        // short of the far edges by up to a pixel.
        const float pad = 0.8f * spacing;
        for (int turn = 0; turn < 2; ++turn) {
          const float yaw = static_cast<float>(rect.angle * M_PI / 180.0) + turn * 0.5f * M_PI;
          Footprint fp;
          fp.yaw = wrapAngle(yaw);
          float a0, a1, b0, b1;
          extents(region, fp.u(), fp.v(), &a0, &a1, &b0, &b1);
          const float su = a1 - a0 + pad, sv = b1 - b0 + pad;
          const float err = std::max(std::fabs(su - m.sx), std::fabs(sv - m.sy));
          if (err < fit.place.err) {
            fp.c = fp.u() * (0.5f * (a0 + a1)) + fp.v() * (0.5f * (b0 + b1));
            fp.sx = m.sx;
            fp.sy = m.sy;
            fit.place.fp = fp;
            fit.place.err = err;
            fit.place.seen_u = su;
            fit.place.seen_v = sv;
          }
        }
        fit.seen = "its top, " + cm(fit.place.seen_u) + " x " + cm(fit.place.seen_v) + " cm at " + cm(top) + " cm,";
      } else {
        if (!ridge || crest.size() < 2) continue;
        // The ridge runs along the model's y; the roof's centre is under it.
        Eigen::Vector2f mean = Eigen::Vector2f::Zero();
        for (const int i : crest) mean += f_.pts[i].p.head<2>();
        mean /= static_cast<float>(crest.size());
        Eigen::Matrix2f cov = Eigen::Matrix2f::Zero();
        for (const int i : crest) {
          const Eigen::Vector2f d = f_.pts[i].p.head<2>() - mean;
          cov += d * d.transpose();
        }
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2f> eig(cov);
        const Eigen::Vector2f w = eig.eigenvectors().col(1);
        Footprint fp;
        fp.yaw = wrapAngle(std::atan2(w.y(), w.x()) - 0.5f * static_cast<float>(M_PI));
        float a0, a1, b0, b1;
        extents(crest, fp.u(), fp.v(), &a0, &a1, &b0, &b1);
        const float length = b1 - b0 + spacing;
        float r0, r1, c0, c1;
        extents(region, fp.u(), fp.v(), &r0, &r1, &c0, &c1);
        const float err = std::fabs(length - m.sy);
        fp.c = fp.u() * (0.5f * (a0 + a1)) + fp.v() * (0.5f * (b0 + b1));
        fp.sx = m.sx;
        fp.sy = m.sy;
        fit.place.fp = fp;
        fit.place.err = err;
        fit.place.seen_u = r1 - r0;
        fit.place.seen_v = length;
        fit.seen = "a ridge " + cm(length) + " cm long at " + cm(top) + " cm, slopes of " +
                   std::to_string(static_cast<int>(std::lround(tilt * 180.0 / M_PI))) + " deg,";
      }
      if (fit.place.err > footprint_tol_) continue;
      // What the camera would see of the whole object must be there (a rim at a contact is a
      // thin crest too, with nothing of a roof under it).
      const float seen_past = contradiction(fit.place.fp, std::max(0.0f, top - m.sz), top, false, m.gable);
      fit.place.err = std::max(fit.place.err, seen_past);
      if (fit.place.err <= footprint_tol_) out.push_back(fit);
    }
    std::sort(out.begin(), out.end(), [](const TopFit& a, const TopFit& b) { return a.place.err < b.place.err; });
    return out;
  }

  // Extents of the points along u and v, the few outermost on each side left out (1 %: a
  // stray pixel of a neighbour must not widen an object).
  void extents(const std::vector<int>& ids, const Eigen::Vector2f& u, const Eigen::Vector2f& v, float* a0, float* a1,
               float* b0, float* b1) const {
    std::vector<float>& a = scratch_a_;
    std::vector<float>& b = scratch_b_;
    a.clear();
    b.clear();
    for (const int i : ids) {
      const Eigen::Vector2f q = f_.pts[i].p.head<2>();
      a.push_back(u.dot(q));
      b.push_back(v.dot(q));
    }
    if (a.empty()) {
      *a0 = *a1 = *b0 = *b1 = 0;
      return;
    }
    const std::size_t k = a.size() / 100;
    auto range = [k](std::vector<float>& x, float* lo, float* hi) {
      std::nth_element(x.begin(), x.begin() + k, x.end());
      *lo = x[k];
      std::nth_element(x.begin(), x.end() - 1 - k, x.end());
      *hi = x[x.size() - 1 - k];
    };
    range(a, a0, a1);
    range(b, b0, b1);
  }

  // ---- what carries a top object ------------------------------------------------------------
  std::vector<Reading> readingsUnder(const Layer& object) {
    std::vector<Reading> out;
    std::vector<int> flat;
    for (std::size_t k = 0; k < models_.size(); ++k)
      if (!models_[k].gable) flat.push_back(static_cast<int>(k));
    std::vector<int> seq;
    // Every stack of flat-topped models whose heights add up to the foot of the object.
    std::function<void(float)> extend = [&](float height) {
      if (std::fabs(height - object.bottom) <= tolerance(seq.size()) && !seq.empty()) {
        std::vector<int> bottom_first(seq.rbegin(), seq.rend());
        out.push_back(evaluate(bottom_first, object));
      }
      if (static_cast<int>(seq.size()) >= kMaxLayers) return;
      for (const int k : flat) {
        if (height + models_[k].sz > object.bottom + tolerance(seq.size() + 1)) continue;
        seq.push_back(k);  // top first while building
        extend(height + models_[k].sz);
        seq.pop_back();
      }
    };
    extend(0.0f);
    return out;
  }

  // Height slack of a stack of n objects (each contact adds a little).
  float tolerance(std::size_t n) const { return height_tol_ * (1.0f + 0.25f * static_cast<float>(n > 0 ? n - 1 : 0)); }

  // How well the points under `object` fit a stack of `models` (bottom first).
  Reading evaluate(const std::vector<int>& models, const Layer& object) {
    Reading r;
    r.models = models;
    float total = 0;
    for (const int k : models) total += models_[k].sz;
    const float scale = object.bottom / total;  // spreads the height mismatch over the layers
    std::vector<float> z(models.size() + 1, 0.0f);
    for (std::size_t j = 0; j < models.size(); ++j) z[j + 1] = z[j] + models_[models[j]].sz * scale;
    std::vector<char> taken(f_.pts.size(), 0);
    for (const int i : object.pts) taken[i] = 1;
    r.layers.resize(models.size());
    Footprint above = object.fp;
    float cost = std::fabs(total - object.bottom);
    r.valid = true;
    for (int j = static_cast<int>(models.size()) - 1; j >= 0; --j) {
      const ObjectModel& m = models_[models[j]];
      const float lo = z[j], hi = z[j + 1];
      // Horizontal points at a band's top are that object's top; walls belong to the band
      // strictly between the boundaries (a wall's rim at a boundary is either object's).
      auto in_band = [&](int i) {
        const Pt& q = f_.pts[i];
        if (q.horizontal) {
          if (std::fabs(q.h - hi) <= kTopOfBand) return true;
          if (j > 0 && std::fabs(q.h - lo) <= kTopOfBand) return false;
        }
        return (j == 0 || q.h > lo + kBoundary) && q.h < hi - kBoundary;
      };
      auto free_in_band = [&](int i) { return !taken[i] && in_band(i); };
      const std::vector<int> seeds = inFootprint(above, kSeedGrow, free_in_band);
      std::vector<int> region = grow(seeds, in_band, &taken, true, true);
      Placement place = placeModel(region, m, above, lo, hi);
      // Parts of it seen apart (the ends of a base on both sides of what stands on it) lie in
      // its footprint too: placed again with them.
      if (!place.hidden) {
        std::vector<char>& in = mark_;
        in.assign(f_.pts.size(), 0);
        for (const int i : region) in[i] = 1;
        std::vector<int> more = region;
        for (const int i : inFootprint(place.fp, kOwnGrow, free_in_band))
          if (!in[i]) more.push_back(i);
        if (more.size() > region.size()) {
          const Placement again = placeModel(more, m, above, lo, hi);
          if (again.err <= std::max(place.err, footprint_tol_)) {
            place = again;
            region.swap(more);
          }
        }
      }
      if (std::getenv("IROPRO_PILE_DEBUG"))
        std::fprintf(stderr,
                     "  layer %d %s band %.3f-%.3f seeds %zu region %zu seen %.3f x %.3f err %.4f hidden %d c %.3f "
                     "%.3f yaw %.2f\n",
                     j, m.name.c_str(), lo, hi, seeds.size(), region.size(), place.seen_u, place.seen_v, place.err,
                     place.hidden, place.fp.c.x(), place.fp.c.y(), place.fp.yaw);
      if (std::getenv("IROPRO_LOOK_DEBUG")) contradiction(place.fp, lo, hi, true);
      if (std::getenv("IROPRO_PILE_DUMP")) {
        static int dump = 0;
        char name[64];
        std::snprintf(name, sizeof(name), "/tmp/pile_%d_%s_%d.txt", dump++, m.name.c_str(), j);
        FILE* fd = std::fopen(name, "w");
        for (const int i : region)
          std::fprintf(fd, "%f %f %f %f %f %f %d %d %d\n", f_.pts[i].p.x(), f_.pts[i].p.y(), f_.pts[i].h,
                       f_.pts[i].n.x(), f_.pts[i].n.y(), f_.pts[i].n.z(), f_.pts[i].horizontal, f_.pts[i].u,
                       f_.pts[i].v);
        std::fclose(fd);
      }
      Layer& layer = r.layers[j];
      layer.model = models[j];
      layer.fp = place.fp;
      layer.bottom = lo;
      layer.top = hi;
      layer.err = place.err;
      layer.hidden = place.hidden;
      layer.seen_u = place.seen_u;
      layer.seen_v = place.seen_v;
      const float carried = overlapFraction(place.fp, above);
      if (carried < 0.25f) {
        layer.err += footprint_tol_;
        if (r.why_not.empty()) r.why_not = "a " + m.name + " there would not carry what stands on it";
      }
      if (layer.err > footprint_tol_) {
        r.valid = false;
        if (r.why_not.empty())
          r.why_not = "the faces seen between " + cm(lo) + " and " + cm(hi) + " cm (" + cm(place.seen_u) + " x " +
                      cm(place.seen_v) + " cm) do not fit a " + m.name;
      }
      for (const int i : region)
        if (place.fp.contains(f_.pts[i].p.head<2>(), kOwnGrow + f_.pts[i].spacing)) {
          layer.pts.push_back(i);
          taken[i] = 1;
        }
      cost += layer.hidden ? kHiddenCost * footprint_tol_ : layer.err;
      above = place.fp;
    }
    r.cost = cost;
    return r;
  }

  // A model placed on the points seen of it, between heights lo and hi: the yaw of their walls
  // (or outline, or of the object it carries), the extents seen along it, and where the points
  // show less than the model, the placement whose surfaces the camera would see (not see past)
  // where it shows them.
  Placement placeModel(const std::vector<int>& region, const ObjectModel& m, const Footprint& above, float lo,
                       float hi) const {
    Placement best;
    if (region.size() < 3) {
      best.hidden = true;
      best.err = 0;
      best.fp = above;
      best.fp.sx = m.sx;
      best.fp.sy = m.sy;
      return best;
    }
    std::vector<cv::Point2f> xy;
    float spacing = 0;
    for (const int i : region) {
      xy.emplace_back(f_.pts[i].p.x(), f_.pts[i].p.y());
      spacing += f_.pts[i].spacing;
    }
    spacing /= static_cast<float>(region.size());
    const float pad = 1.0f * spacing;
    const float rect_yaw = static_cast<float>(cv::minAreaRect(xy).angle * M_PI / 180.0);
    const float quarter = 0.5f * static_cast<float>(M_PI);
    // The walls' normals give a box's yaw best (modulo 90 deg: the circular mean of 4x angle);
    // without enough of them, the outline's, the carried object's, and every 15 deg.
    std::vector<float> yaws;
    float wall_yaw;
    if (wallYaw(region, &wall_yaw)) {
      yaws = {wall_yaw, wall_yaw + quarter};
    } else {
      yaws = {rect_yaw, rect_yaw + quarter, above.yaw, above.yaw + quarter};
      for (int k = 0; k < 12; ++k) yaws.push_back(static_cast<float>(k) * quarter / 6.0f);
    }
    for (const float yaw : yaws) {
      Footprint fp;
      fp.yaw = wrapAngle(yaw);
      fp.sx = m.sx;
      fp.sy = m.sy;
      const Eigen::Vector2f u = fp.u(), v = fp.v();
      float a0, a1, b0, b1;
      extents(region, u, v, &a0, &a1, &b0, &b1);
      const float su = a1 - a0 + pad, sv = b1 - b0 + pad;
      const float overflow = std::max(std::max(0.0f, su - m.sx), std::max(0.0f, sv - m.sy));
      if (overflow > best.err) continue;
      // Where along each axis the model may lie: centred on what was seen, or from either end
      // of it when it shows less than the model.
      std::vector<float> along_u = {0.5f * (a0 + a1)}, along_v = {0.5f * (b0 + b1)};
      if (su < m.sx) {
        along_u.push_back(a0 - 0.5f * pad + 0.5f * m.sx);
        along_u.push_back(a1 + 0.5f * pad - 0.5f * m.sx);
      }
      if (sv < m.sy) {
        along_v.push_back(b0 - 0.5f * pad + 0.5f * m.sy);
        along_v.push_back(b1 + 0.5f * pad - 0.5f * m.sy);
      }
      for (const float cu : along_u)
        for (const float cv : along_v) {
          fp.c = u * cu + v * cv;
          const float err = std::max(overflow, contradiction(fp, lo, hi));
          if (err >= best.err) continue;
          best.fp = fp;
          best.err = err;
          best.seen_u = su;
          best.seen_v = sv;
        }
    }
    return best;
  }

  // How much of a box placed at fp between heights lo and hi the camera would have seen where
  // it sees past it, as metres of error: the fraction of its visible surface points that are
  // contradicted, times kContradictionScale. 0 when the camera model is unknown.
  float contradiction(const Footprint& fp, float lo, float hi, bool verbose = false, bool gable = false) const {
    if (!f_.canProject()) return 0.0f;
    const Eigen::Vector3f up = table_.normal;
    auto at = [&](float du, float dv, float h) {
      const Eigen::Vector2f q = fp.c + fp.u() * du + fp.v() * dv;
      Eigen::Vector3f x(q.x(), q.y(), table_.surfaceZ(q.x(), q.y()));
      return Eigen::Vector3f(x + up * h);
    };
    int seen = 0, wrong = 0;
    const bool dbg = verbose;
    auto test = [&](const Eigen::Vector3f& x) {
      const int r = f_.look(x);
      seen += r == 0 || r == -1;
      wrong += r == -1;
      if (dbg) std::fprintf(stderr, "    look %.3f %.3f %.3f -> %d\n", x.x(), x.y(), x.z(), r);
    };
    constexpr int kGrid = 4;
    const float inset = 0.7f;  // of each side: samples keep off the edges, where pixels mix
    // A gable's walls end at the eaves; its two slopes rise from there to the ridge (along v).
    const float eave = gable ? lo + kEave * (hi - lo) : hi;
    for (int i = 0; i < kGrid; ++i)
      for (int j = 0; j < kGrid; ++j) {
        const float a = inset * ((i + 0.5f) / kGrid - 0.5f), b = inset * fp.sy * ((j + 0.5f) / kGrid - 0.5f);
        if (!gable) {
          test(at(a * fp.sx, b, hi));
        } else {
          const float h = hi - (hi - eave) * std::fabs(2.0f * a);
          test(at(a * fp.sx, b, h));
        }
      }
    const float hs[3] = {lo + 0.2f * (eave - lo), lo + 0.5f * (eave - lo), lo + 0.8f * (eave - lo)};
    for (int wall = 0; wall < 4; ++wall) {
      const float sign = wall < 2 ? 1.0f : -1.0f;
      const bool across_u = wall % 2 == 0;  // the wall's normal is +-u
      const Eigen::Vector2f n = (across_u ? fp.u() : fp.v()) * sign;
      const float half = 0.5f * (across_u ? fp.sx : fp.sy);
      // Walls seen at a grazing angle (or not at all) prove nothing: a pixel off and the camera
      // sees past them.
      const Eigen::Vector3f mid = at(across_u ? sign * half : 0.0f, across_u ? 0.0f : sign * half, 0.5f * (lo + eave));
      const Eigen::Vector3f ray = (f_.viewpoint() - mid).normalized();
      if (Eigen::Vector3f(n.x(), n.y(), 0.0f).dot(ray) < kGrazing) continue;
      const float width = across_u ? fp.sy : fp.sx;
      for (int i = 0; i < kGrid; ++i)
        for (const float h : hs) {
          const float t = inset * width * ((i + 0.5f) / kGrid - 0.5f);
          const float du = across_u ? sign * half : t, dv = across_u ? t : sign * half;
          test(at(du, dv, h));
        }
    }
    if (seen < 4) return 0.0f;
    return kContradictionScale * static_cast<float>(wrong) / static_cast<float>(seen);
  }

  // Yaw (modulo 90 deg) of the walls among `ids`: false when fewer than a few wall points.
  bool wallYaw(const std::vector<int>& ids, float* yaw) const {
    double c = 0, s = 0;
    int n = 0;
    for (const int i : ids) {
      const Pt& q = f_.pts[i];
      if (!q.has_normal || !q.interior || q.horizontal) continue;
      const Eigen::Vector2f w = q.n.head<2>();
      const float len = w.norm();
      if (len < 0.95f) continue;  // a wall, not a slope
      const float a = 4.0f * std::atan2(w.y(), w.x());
      c += std::cos(a);
      s += std::sin(a);
      ++n;
    }
    if (n < 6 || std::hypot(c, s) < 0.8 * n) return false;  // too few, or no common direction
    *yaw = static_cast<float>(std::atan2(s, c) / 4.0);
    return true;
  }

  // The best reading, the prior choosing among the nearly equal; what the prior says goes into
  // `note`.
  Reading choose(std::vector<Reading>& readings, const std::vector<int>& expected, std::string* note) const {
    Reading none;
    std::sort(readings.begin(), readings.end(), [](const Reading& a, const Reading& b) {
      if (a.valid != b.valid) return a.valid;
      return a.cost < b.cost;
    });
    if (readings.empty()) return none;
    std::size_t pick = 0;
    if (!expected.empty()) {
      const std::vector<int> under(expected.begin(), expected.end() - 1);
      for (std::size_t k = 0; k < readings.size(); ++k) {
        if (readings[k].models != under) continue;
        if (readings[k].valid && readings[k].cost <= readings[0].cost + kPriorMargin) {
          pick = k;
          *note = "; as the robot expected";
        } else {
          *note = "; the robot expected " + names(under) + " under it, which the points refute (" +
                  (readings[k].why_not.empty() ? "a better reading fits" : readings[k].why_not) + ")";
        }
        break;
      }
      if (note->empty() && !under.empty())
        *note = "; the robot expected " + names(under) + " under it, which the heights refute";
    }
    return readings[pick];
  }

  std::string names(const std::vector<int>& models) const {
    std::string out;
    for (std::size_t k = 0; k < models.size(); ++k) out += (k ? ", " : "") + models_[models[k]].name;
    return out.empty() ? "nothing" : out;
  }

  // Model indices of the expected objects standing where `fp` is, bottom first.
  std::vector<int> expectedStack(const Footprint& fp) const {
    std::vector<std::pair<double, int>> found;
    if (!prior_) return {};
    for (const auto& e : *prior_) {
      const Eigen::Vector2f c(static_cast<float>(e.box.cx), static_cast<float>(e.box.cy));
      if ((c - fp.c).norm() > 0.045f) continue;
      for (std::size_t k = 0; k < models_.size(); ++k)
        if (models_[k].name == e.type) found.emplace_back(e.box.cz - 0.5 * e.box.sz, static_cast<int>(k));
    }
    std::sort(found.begin(), found.end());
    std::vector<int> out;
    for (const auto& f : found) out.push_back(f.second);
    return out;
  }

  // ---- results ------------------------------------------------------------------------------
  void emit(Layer& object, const std::string& seen, Reading& reading, float bottom, const std::string& prior_note,
            const std::vector<int>& expected) {
    (void)expected;
    const ObjectModel& m = models_[object.model];
    for (const auto& l : reading.layers)
      for (const int i : l.pts) avail_[i] = 0;
    std::string text = m.name + ": " + seen + " fits a " + m.name + " within " + cm(object.err) + " cm";
    const bool carried = reading.valid;
    int below = -1;
    if (carried) {
      // the stack, bottom first
      const std::string stack = names(reading.models) + ", " + m.name;
      for (std::size_t j = 0; j < reading.layers.size(); ++j) {
        Layer& l = reading.layers[j];
        const ObjectModel& lm = models_[l.model];
        std::string note = lm.name + ": ";
        if (l.hidden) {
          note += "hidden, but the " + cm(l.top - l.bottom) + " cm under the " +
                  models_[j + 1 < reading.layers.size() ? reading.layers[j + 1].model : object.model].name +
                  " above it is a " + lm.name + "'s height";
        } else {
          note += "the faces seen from " + cm(l.bottom) + " to " + cm(l.top) + " cm (" + cm(l.seen_u) + " x " +
                  cm(l.seen_v) + " cm) fit a " + lm.name + " within " + cm(l.err) + " cm";
        }
        note += " (stack " + stack + ")";
        if (j == 0) note += prior_note;
        below = add(l, lm, below, note);
      }
    } else if (bottom > snap_) {
      text += "; what carries it (" + cm(bottom) + " cm high) fits no stack of known types" +
              (reading.why_not.empty() ? "" : ": " + reading.why_not);
    }
    for (const int i : object.pts) avail_[i] = 0;
    if (!carried) text += prior_note;
    object.bottom = bottom;
    add(object, m, carried ? below : -1, text);
  }

  int add(const Layer& l, const ObjectModel& m, int supported_by, const std::string& note) {
    DetectedObject o;
    Footprint fp = l.fp;
    UprightBox b = fp.box();
    const float bottom = std::max(0.0f, l.bottom);
    b.sz = m.sz;
    b.cz = table_.surfaceZ(fp.c.x(), fp.c.y()) + bottom + 0.5f * m.sz;
    o.box = b;
    o.top_height = bottom + m.sz;
    o.bottom_height = bottom < snap_ && supported_by < 0 ? 0.0f : bottom;
    o.supported_by = supported_by;
    o.type = m.name;
    o.note = note;
    double r = 0, g = 0, bl = 0;
    for (const int i : l.pts) {
      o.indices.push_back(f_.pts[i].index);
      r += f_.pts[i].chroma.x() * f_.pts[i].brightness * 3.0f;
      g += f_.pts[i].chroma.y() * f_.pts[i].brightness * 3.0f;
      bl += f_.pts[i].chroma.z() * f_.pts[i].brightness * 3.0f;
    }
    if (!l.pts.empty()) {
      o.has_color = true;
      o.r = static_cast<float>(r / l.pts.size());
      o.g = static_cast<float>(g / l.pts.size());
      o.b = static_cast<float>(bl / l.pts.size());
    }
    objects.push_back(std::move(o));
    return static_cast<int>(objects.size()) - 1;
  }

  const Frame& f_;
  const std::vector<ObjectModel>& models_;
  float height_tol_, footprint_tol_, color_;
  std::size_t min_points_;
  float snap_;
  const std::vector<ExpectedObject>* prior_;
  const TableModel& table_;
  float min_height_;
  std::vector<char> avail_;                               // not claimed by an object read
  std::vector<char> skip_;                                // examined, and no model explains it from its top
  std::unordered_map<long long, std::vector<int>> grid_;  // 2 cm cells of the points
  mutable std::vector<char> mark_;
  mutable std::vector<float> scratch_a_, scratch_b_;
  const std::vector<int>* pile_ = nullptr;
};

}  // namespace

std::vector<DetectedObject> PileInterpreter::interpret(const Cloud& cloud, const pcl::Indices& points,
                                                       const TableModel& table, const Eigen::Vector3f& viewpoint,
                                                       pcl::Indices* unexplained) const {
  if (models_.empty() || !cloud.isOrganized() || points.empty()) {
    if (unexplained) *unexplained = points;
    return {};
  }
  const Frame frame(cloud, points, table, viewpoint, connect_, connect_pixels_);
  Reader reader(frame, models_, height_tol_, footprint_tol_, color_threshold_, min_points_, snap_, prior_, table);
  reader.run();
  if (unexplained) {
    unexplained->clear();
    for (const int i : reader.unexplained) unexplained->push_back(frame.pts[i].index);
    std::sort(unexplained->begin(), unexplained->end());
  }
  for (auto& o : reader.objects) o.box = canonicalize(o.box);
  return std::move(reader.objects);
}

}  // namespace perception
}  // namespace iropro
