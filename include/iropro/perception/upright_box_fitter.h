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
  // Fraction of the smaller footprint that the two must share (default 0.2).
  void setMinOverlap(float fraction) { min_overlap_ = fraction; }
  // How far the lower object's top may be above the upper one's lowest point (default 0.02).
  void setContactTolerance(float metres) { contact_ = metres; }
  void setTableSnapHeight(float metres) { snap_ = metres; }
  // Grow a supporter seen as a sliver to reach under what it carries (default true). Right for
  // the cell's blocks (a cube whose top a roof hides), wrong for a real pillar under a wide box.
  void setGrowHidden(bool on) { grow_hidden_ = on; }
  // Objects typed by their model (DetectedObject::type) keep their support and box.
  // `seen_under[k]`: the camera sees into the space under object k (FreeSpaceUnderTest), so it
  // cannot stand on the table: any object touching it at its foot supports it, sliver or not.
  void resolve(std::vector<DetectedObject>& objects, const TableModel& table,
               const std::vector<bool>* seen_under = nullptr) const;

 private:
  float min_overlap_ = 0.2f;
  float contact_ = 0.02f;
  float snap_ = 0.035f;
  bool grow_hidden_ = true;
};

// Whether an organized cloud shows what is under an object: pixels next to the object's lowest
// points that lie inside its footprint and lower than its foot. An object standing on the
// table hides that space (or something in front of it does); one resting on a narrower object
// lets the camera see into it (a cube on a base block, under its 1.3 cm overhang).
class FreeSpaceUnderTest {
 public:
  void setSearchPixels(int n) { pixels_ = n; }  // how far from the foot to look (default 4)
  bool seesUnder(const Cloud& cloud, const DetectedObject& object, const TableModel& table) const;

 private:
  int pixels_ = 4;
};

// Footprint overlap area of two upright boxes (square metres).
double footprintOverlap(const UprightBox& a, const UprightBox& b);

}  // namespace perception
}  // namespace iropro
