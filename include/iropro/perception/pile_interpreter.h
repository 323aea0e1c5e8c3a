// Piles of known objects: which objects of the work cell's types stand where, one on another.
//
// The generic grouping (convexity, colour, stack steps) cannot cut a cube standing flush on a
// cube of the same colour, and it sees a base whose middle a cube hides as two pieces. Objects
// of known shapes can be read from the top down instead: the highest surface of a pile is the
// top of an object that nothing stands on, and its shape says which (a flat rectangle of a
// cube's or a base's size, or a roof's ridge). That object's height puts its foot at a known
// height; what carries it must fill the pile from the table up to there, with flat-topped
// objects whose heights add up, and whose faces seen in each height band fit their sizes.
// Several such stacks are tried; the best explains every band. What no stack explains is left
// to the generic grouping, and reported as unknown with the reason.
//
// A prior (what the robot's world model expects: the objects of a stack and their types) only
// chooses among readings the points support equally well; one the points contradict is refuted
// and named in the note, never taken over.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "iropro/perception/types.h"

namespace iropro {
namespace perception {

// A type of object: its box (x, y about its own yaw, z up) and the shape of its top.
struct ObjectModel {
  std::string name;
  float sx = 0, sy = 0, sz = 0;
  bool gable = false;  // no flat top: two slopes meeting in a ridge along the model's y
};

// "cube 0.066 0.066 0.05 box; base 0.04 0.11 0.04 box; roof 0.04 0.067 0.05 gable"
// (";"-separated; the shape word is optional, box by default). An empty text is no models.
// False with a message naming the entry on bad input.
bool parseObjectModels(const std::string& text, std::vector<ObjectModel>* models, std::string* error);

// An object the robot expects, with its type and box in base (the prior).
struct ExpectedObject {
  std::string name;
  std::string type;
  UprightBox box;
};

class PileInterpreter {
 public:
  void setModels(const std::vector<ObjectModel>& models) { models_ = models; }
  // Height slack of a stack: the sum of its objects' heights against the pile's (default 0.008).
  void setHeightTolerance(float metres) { height_tol_ = metres; }
  // How far the sides seen may exceed a type's, or a top face differ from it (default 0.012).
  void setFootprintTolerance(float metres) { footprint_tol_ = metres; }
  // Neighbouring pixels farther apart than this plus `gap_pixels` pixel spacings are not one
  // surface (default 0.004 m and 3).
  void setConnectDistance(float metres, float pixels) {
    connect_ = metres;
    connect_pixels_ = pixels;
  }
  // Chromaticity step between neighbouring pixels that separates objects side by side in one
  // height band (0 = colour unused; default 0).
  void setColorThreshold(float threshold) { color_threshold_ = threshold; }
  // Objects with fewer points are not reported; piles with fewer are left alone (default 40).
  void setMinPoints(std::size_t n) { min_points_ = n; }
  // A foot lower than this above the table stands on the table (default 0.035).
  void setTableSnapHeight(float metres) { snap_ = metres; }
  void setPrior(const std::vector<ExpectedObject>* prior) { prior_ = prior; }

  // Objects read from the piles of `points` (base-frame, organized `cloud`): typed boxes of
  // their models' size, `supported_by` within the returned list, a note each saying why.
  // Points of piles (or parts) that no model explains go to `unexplained`.
  std::vector<DetectedObject> interpret(const Cloud& cloud, const pcl::Indices& points, const TableModel& table,
                                        const Eigen::Vector3f& viewpoint, pcl::Indices* unexplained) const;

  // Why a box of the generic grouping is no known type: "9.5 x 4.0 x 4.0 cm: fits no type
  // (nearest: base 4.0 x 11.0 x 4.0 cm, 1.5 cm off)".
  std::string unknownNote(const UprightBox& box) const;

 private:
  std::vector<ObjectModel> models_;
  float height_tol_ = 0.008f;
  float footprint_tol_ = 0.012f;
  float connect_ = 0.004f;
  float connect_pixels_ = 3.0f;
  float color_threshold_ = 0.0f;
  std::size_t min_points_ = 40;
  float snap_ = 0.035f;
  const std::vector<ExpectedObject>* prior_ = nullptr;
};

}  // namespace perception
}  // namespace iropro
