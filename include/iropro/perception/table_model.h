// From the table plane to the region where objects can be: the table's outline (convex hull of
// its points) and the points standing above it inside that outline.
#pragma once

#include <pcl/types.h>

#include "iropro/perception/horizontal_plane_finder.h"
#include "iropro/perception/types.h"

namespace iropro {
namespace perception {

// Builds the TableModel (hull, extent, height) of a fitted plane.
class TableModelBuilder {
 public:
  // At most this many inliers go into the hull (evenly spaced); the outline of 100k table
  // points is as well defined by 4000 of them, at a fraction of the cost.
  void setMaxHullPoints(std::size_t n) { max_hull_points_ = n < 3 ? 3 : n; }
  TableModel build(const Cloud& cloud, const PlaneFit& plane) const;

 private:
  std::size_t max_hull_points_ = 4000;
};

// Selects the points between two heights above the table whose x-y lies inside its hull.
class AboveTableSelector {
 public:
  void setMinHeight(float metres) { min_height_ = metres; }  // default 0.025
  void setMaxHeight(float metres) { max_height_ = metres; }  // default 0.5
  // Points up to this far outside the hull still count (overhangs at the table edge; default 0).
  void setHullMargin(float metres) { hull_margin_ = metres; }
  // `candidates` are finite points (e.g. the crop box output); the result keeps their order.
  pcl::Indices select(const Cloud& cloud, const pcl::Indices& candidates, const TableModel& table) const;

 private:
  float min_height_ = 0.025f;
  float max_height_ = 0.5f;
  float hull_margin_ = 0.0f;
};

}  // namespace perception
}  // namespace iropro
