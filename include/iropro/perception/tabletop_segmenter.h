// The whole tabletop pipeline, one stage per module:
//   cloud -> base frame and crop box (in place, one pass) -> table plane (HorizontalPlaneFinder)
//   -> table outline (TableModelBuilder) -> points above it (AboveTableSelector) -> objects:
//   patches (Organized/VoxelPatchBuilder) grouped by convexity (ConvexPatchGrouper), refined
//   (StackSplitter, OcclusionMerger, ContainerMerger, absorbFragments, CreaseRefiner), or plain
//   distance clustering (EuclideanGrouper) -> boxes (UprightBoxFitter) -> what rests on what
//   (FreeSpaceUnderTest, SupportResolver).
// The node and segment_pcd are thin shells around TabletopSegmenter; both read its parameters
// by the names listed by tabletopParamList().
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "iropro/perception/pile_interpreter.h"
#include "iropro/perception/types.h"

namespace iropro {
namespace perception {

// Every setting of the pipeline. Defaults are the work cell's (config/workcell.yaml,
// `perception`), for the torso Kinect looking at the table in `base`.
struct TabletopParams {
  // Crop box in base (metres).
  double crop_x_min = 0.0, crop_x_max = 1.0;
  double crop_y_min = -0.65, crop_y_max = 0.60;
  double crop_z_min = -0.5, crop_z_max = 2.0;
  // Table plane.
  double plane_max_angle_deg = 10.0;
  int table_min_points = 5000;
  double plane_inlier_distance = 0.03;
  double plane_refine_distance = 0.01;
  int plane_sample_stride = 4;
  int plane_max_iterations = 200;
  // Object points: between these heights above the table, inside its outline (+ margin).
  double object_min_height = 0.025;
  double object_max_height = 0.5;
  double hull_margin = 0.0;
  // Grouping: "convex" (patches + LCCP), "euclidean", or "auto" (convex for organized clouds and
  // for unorganized ones whose sensor origin is above the table, euclidean otherwise).
  std::string clustering = "auto";
  double cluster_tolerance = 0.01;
  double cluster_tolerance_per_metre = 0.005;  // organized: pixels seen at a slant lie apart
  int cluster_min_points = 100;
  int cluster_max_points = 8000;
  int patch_block_pixels = 8;
  double patch_cell_size = 0.02;
  double concavity_tolerance_deg = 25.0;
  bool smoothness_check = false;
  double smoothness_threshold = 0.1;
  bool sanity_check = false;
  int k_factor = 0;           // PCL LCCP only
  bool use_pcl_lccp = false;  // PCL's LCCPSegmentation instead of the same criteria inline
  int min_segment_patches = 2;
  // Chromaticity difference that separates touching patches (0 = colour unused): the work
  // cell's blocks are plain red, blue and green; printed boxes would fall apart with it.
  double color_threshold = 0.15;
  // Refinements of the convex grouping (see segment_refinement.h).
  bool stack_split = true;
  double stack_step_height = 0.02;
  double stack_margin = 0.015;
  int stack_min_level_points = 100;
  bool occlusion_merge = true;
  double occlusion_max_angle_deg = 10.0;
  double occlusion_max_distance = 0.015;
  int occlusion_min_face_points = 100;
  bool container_merge = true;
  double container_min_concavity = 0.04;
  bool absorb_fragments = true;
  bool crease_refinement = true;
  // Point counts (table, cluster, level and face sizes), patch_block_pixels and
  // cluster_tolerance_per_metre are for an organized frame this wide; other widths scale them
  // (counts by area). 0 = never scale.
  int reference_width = 640;
  // Boxes.
  double box_trim_fraction = 0.0;
  double table_snap_height = 0.035;
  double support_min_overlap = 0.2;
  double support_contact_tolerance = 0.02;
  bool support_grow_hidden = true;
  // Known object types (PileInterpreter): "name sx sy sz [box|gable]; ...", the work cell's
  // (config/workcell.yaml object_types) by default; "" reads every cluster as an unknown box.
  std::string object_models = "cube 0.066 0.066 0.05 box; base 0.04 0.11 0.04 box; roof 0.04 0.067 0.05 gable";
  double model_height_tolerance = 0.008;
  double model_footprint_tolerance = 0.012;
  double model_connect_distance = 0.004;
  double model_connect_pixels = 3.0;
};

// A parameter's name, kind and where it lives, for reading them from ROS or a command line.
struct ParamInfo {
  enum Kind { DOUBLE, INT, BOOL, STRING };
  const char* name;
  Kind kind;
  const char* help;
  double TabletopParams::*d = nullptr;
  int TabletopParams::*i = nullptr;
  bool TabletopParams::*b = nullptr;
  std::string TabletopParams::*s = nullptr;
};
const std::vector<ParamInfo>& tabletopParamList();
// Sets one parameter from text ("0.02", "true", "convex"). False with a message saying what is
// wrong with which name on bad input.
bool setTabletopParam(TabletopParams& params, const std::string& name, const std::string& value, std::string* error);
// Checks ranges and relations (min < max, known clustering); the message names the parameter.
bool validateTabletopParams(const TabletopParams& params, std::string* error);

class TabletopSegmenter {
 public:
  // Both throw std::invalid_argument (naming the parameter) for settings that cannot work.
  explicit TabletopSegmenter(const TabletopParams& params = TabletopParams());
  void setParams(const TabletopParams& params);
  const TabletopParams& params() const { return params_; }

  // Moves `cloud` into the base frame in place (its only copy is the caller's: a 640x480 frame
  // is not duplicated), then segments it. cloud.sensor_origin_ (cloud frame) is the viewpoint.
  // `prior`: the objects the robot expects (in base), a prior the points confirm or refute
  // (PileInterpreter); null or empty for none.
  SegmentationOutput segment(Cloud& cloud, const Eigen::Isometry3f& cloud_to_base, bool has_color = true,
                             const std::vector<ExpectedObject>* prior = nullptr) const;

 private:
  TabletopParams params_;
  std::vector<ObjectModel> models_;
};

}  // namespace perception
}  // namespace iropro
