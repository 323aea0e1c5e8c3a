// What the teaching core needs of each object: an upright box (footprint rectangle about the
// vertical, bottom and top), its mean colour and its point count; and which object rests on
// which, because a box on another box starts at that box's top, not at the table.
#pragma once

#include <vector>

#include <pcl/types.h>

#include "iropro/perception/types.h"

namespace iropro {
namespace perception {

class UprightBoxFitter {
 public:
  // Fraction of the points ignored at each end of every extent (stray points at depth edges;
  // default 0: the exact extremes).
  void setTrimFraction(float fraction) { trim_ = fraction < 0 ? 0 : (fraction > 0.2f ? 0.2f : fraction); }
  // A bottom lower than this above the table is taken to stand on the table: the points within
  // the object min height of the table were never seen as object points (default 0.035).
  void setTableSnapHeight(float metres) { snap_ = metres; }
  void setUseColor(bool on) { use_color_ = on; }
  // Fits the box of `indices` (base-frame points) over `table`.
  DetectedObject fit(const Cloud& cloud, const pcl::Indices& indices, const TableModel& table) const;

 private:
  float trim_ = 0.0f;
  float snap_ = 0.035f;
  bool use_color_ = true;
};

// Sets bottoms: an object whose lowest point is above the snap height rests on the object below
// its footprint whose top is nearest under that point, or, with none, on the table (it is then
// hidden at its foot, and the table is the better guess for its bottom). A supporter seen only
// as a sliver beside the object (its top hidden by it) is grown to reach under the object.
class SupportResolver {
 public:
  // Fraction of the upper footprint that must overlap the lower one (default 0.2).
  void setMinOverlap(float fraction) { min_overlap_ = fraction; }
  // How far the lower object's top may be above the upper one's lowest point (default 0.02).
  void setContactTolerance(float metres) { contact_ = metres; }
  void setTableSnapHeight(float metres) { snap_ = metres; }
  void resolve(std::vector<DetectedObject>& objects, const TableModel& table) const;

 private:
  float min_overlap_ = 0.2f;
  float contact_ = 0.02f;
  float snap_ = 0.035f;
};

// Footprint overlap area of two upright boxes (square metres).
double footprintOverlap(const UprightBox& a, const UprightBox& b);

}  // namespace perception
}  // namespace iropro
