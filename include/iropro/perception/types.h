// Vocabulary shared by the tabletop perception modules: the point type, the table model, the
// objects found on it and the outcome of one segmentation.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/types.h>
#include <Eigen/Core>

#include "iropro/common/landmark.h"

namespace iropro {
namespace perception {

// Kinect-class clouds carry colour; clouds without it load into the same type (colour unused).
using PointT = pcl::PointXYZRGBA;
using Cloud = pcl::PointCloud<PointT>;

// The codes of iropro/SegmentationResult, kept numerically equal so the node can copy them.
enum class Status : std::uint8_t {
  OK = 0,
  NO_CLOUD = 1,
  EMPTY_CLOUD = 2,
  NO_VALID_POINTS = 3,
  NO_PLANE = 4,
  NO_OBJECTS = 5,
  TF_ERROR = 6,
};

// "OK", "NO_PLANE", ...: the name a log line or a JSON consumer expects.
const char* statusName(Status status);

// The supporting table: a horizontal plane, where its points lie, and its extent.
struct TableModel {
  // Unit normal pointing up (z > 0) and offset: height(p) = normal.dot(p) + offset.
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  float offset = 0.0f;
  // Convex hull of the table's points projected on the base x-y plane (counter-clockwise).
  std::vector<Eigen::Vector2f> hull;
  // Minimum-area rectangle around the hull, at the table height (sz = 0).
  UprightBox extent;
  std::size_t inlier_count = 0;

  float heightOf(const Eigen::Vector3f& p) const { return normal.dot(p) + offset; }
  // Height of the table surface (base z) below an x-y location.
  float surfaceZ(float x, float y) const { return -(normal.x() * x + normal.y() * y + offset) / normal.z(); }
};

// One object on the table, in the base frame.
struct DetectedObject {
  UprightBox box;              // centre, extents (x, y about its yaw; z = own height), yaw
  float top_height = 0.0f;     // its top above the table surface
  float bottom_height = 0.0f;  // its bottom above the table (0 unless it rests on another object)
  int supported_by = -1;       // index of the object it rests on, -1 for the table
  bool has_color = false;
  float r = 0.5f, g = 0.5f, b = 0.5f;  // mean colour, 0..1
  pcl::Indices indices;                // its points, as indices into the segmented cloud
  // With object models (PileInterpreter): the model's name, or "unknown"; empty without them.
  // A typed object's box is the model's, placed on what was seen; `note` says why.
  std::string type;
  std::string note;
};

// Wall-clock seconds of each stage, in pipeline order (for the bench and the node's debug log).
using StageTimes = std::vector<std::pair<std::string, double>>;

// What one run of the pipeline produced.
struct SegmentationOutput {
  Status status = Status::NO_CLOUD;
  std::string message;
  bool has_table = false;
  TableModel table;
  pcl::Indices table_indices;  // the table plane's points (for pictures and debugging)
  std::vector<DetectedObject> objects;
  double seconds = 0.0;      // wall clock
  double cpu_seconds = 0.0;  // this thread's CPU time: what a shared machine cannot inflate
  StageTimes stages;
};

}  // namespace perception
}  // namespace iropro
