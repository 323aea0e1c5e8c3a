#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "iropro/perception/tabletop_segmenter.h"

namespace iropro {
namespace perception {

namespace {

ParamInfo dbl(const char* name, double TabletopParams::*m, const char* help) {
  ParamInfo p{name, ParamInfo::DOUBLE, help};
  p.d = m;
  return p;
}
ParamInfo integer(const char* name, int TabletopParams::*m, const char* help) {
  ParamInfo p{name, ParamInfo::INT, help};
  p.i = m;
  return p;
}
ParamInfo boolean(const char* name, bool TabletopParams::*m, const char* help) {
  ParamInfo p{name, ParamInfo::BOOL, help};
  p.b = m;
  return p;
}
ParamInfo text(const char* name, std::string TabletopParams::*m, const char* help) {
  ParamInfo p{name, ParamInfo::STRING, help};
  p.s = m;
  return p;
}

}  // namespace

const std::vector<ParamInfo>& tabletopParamList() {
  using P = TabletopParams;
  static const std::vector<ParamInfo> list = {
      dbl("crop_x_min", &P::crop_x_min, "crop box in base, metres"),
      dbl("crop_x_max", &P::crop_x_max, "crop box in base, metres"),
      dbl("crop_y_min", &P::crop_y_min, "crop box in base, metres"),
      dbl("crop_y_max", &P::crop_y_max, "crop box in base, metres"),
      dbl("crop_z_min", &P::crop_z_min, "crop box in base, metres"),
      dbl("crop_z_max", &P::crop_z_max, "crop box in base, metres"),
      dbl("plane_max_angle_deg", &P::plane_max_angle_deg, "largest tilt of the table plane"),
      integer("table_min_points", &P::table_min_points, "fewest points a table needs"),
      dbl("plane_inlier_distance", &P::plane_inlier_distance, "RANSAC inlier band, metres"),
      dbl("plane_refine_distance", &P::plane_refine_distance, "least-squares refit band, metres"),
      integer("plane_sample_stride", &P::plane_sample_stride, "RANSAC sees every n-th row/column"),
      integer("plane_max_iterations", &P::plane_max_iterations, "RANSAC iterations at most"),
      dbl("object_min_height", &P::object_min_height, "object points start this far above the table"),
      dbl("object_max_height", &P::object_max_height, "and end this far above it"),
      dbl("hull_margin", &P::hull_margin, "points this far outside the table outline still count"),
      text("clustering", &P::clustering, "convex | euclidean | auto"),
      dbl("cluster_tolerance", &P::cluster_tolerance, "largest gap inside one object, metres"),
      dbl("cluster_tolerance_per_metre", &P::cluster_tolerance_per_metre,
          "gap allowance added per metre of range (organized clouds)"),
      integer("cluster_min_points", &P::cluster_min_points, "smaller clusters are noise"),
      integer("cluster_max_points", &P::cluster_max_points, "larger clusters are not objects"),
      integer("patch_block_pixels", &P::patch_block_pixels, "patch tile size, organized clouds"),
      dbl("patch_cell_size", &P::patch_cell_size, "patch cell size, unorganized clouds, metres"),
      dbl("concavity_tolerance_deg", &P::concavity_tolerance_deg, "concave connections flatter than this still join"),
      boolean("smoothness_check", &P::smoothness_check, "split patches offset along their normals"),
      dbl("smoothness_threshold", &P::smoothness_threshold, "slack of the smoothness check"),
      boolean("sanity_check", &P::sanity_check, "LCCP's sanity criterion"),
      integer("k_factor", &P::k_factor, "LCCP's extended convexity (use_pcl_lccp only)"),
      boolean("use_pcl_lccp", &P::use_pcl_lccp, "group with PCL's LCCPSegmentation (slower)"),
      dbl("color_threshold", &P::color_threshold, "chromaticity step that separates patches (0 = off)"),
      integer("min_segment_patches", &P::min_segment_patches, "smaller segments join a neighbour"),
      boolean("stack_split", &P::stack_split, "split groups at horizontal surfaces things stand on"),
      dbl("stack_step_height", &P::stack_step_height, "rise above a surface that counts as standing on it"),
      dbl("stack_margin", &P::stack_margin, "outline margin when assigning patches to surfaces"),
      integer("stack_min_level_points", &P::stack_min_level_points, "points of a horizontal surface"),
      boolean("occlusion_merge", &P::occlusion_merge, "join coplanar pieces with an occluder between"),
      dbl("occlusion_max_angle_deg", &P::occlusion_max_angle_deg, "largest angle between the pieces"),
      dbl("occlusion_max_distance", &P::occlusion_max_distance, "largest offset between their planes"),
      integer("occlusion_min_face_points", &P::occlusion_min_face_points, "points of a piece's face"),
      boolean("container_merge", &P::container_merge, "concave insides join the outside at their rim"),
      dbl("container_min_concavity", &P::container_min_concavity, "mean concavity of an inside"),
      boolean("absorb_fragments", &P::absorb_fragments, "small groups join the group they touch most"),
      boolean("crease_refinement", &P::crease_refinement, "seam points go to the nearest face plane"),
      integer("reference_width", &P::reference_width, "counts are for organized frames this wide (0: as given)"),
      dbl("box_trim_fraction", &P::box_trim_fraction, "points ignored at each end of an extent"),
      dbl("table_snap_height", &P::table_snap_height, "lower bottoms stand on the table, metres"),
      dbl("support_min_overlap", &P::support_min_overlap, "footprint overlap to rest on an object"),
      dbl("support_contact_tolerance", &P::support_contact_tolerance,
          "gap between a top and the bottom resting on it, metres"),
      boolean("support_grow_hidden", &P::support_grow_hidden,
              "a supporter seen as a sliver reaches under what it carries"),
      text("object_models", &P::object_models, "known object types 'name sx sy sz [box|gable]; ...' ('' = none)"),
      dbl("model_height_tolerance", &P::model_height_tolerance, "a stack's heights against its pile's, metres"),
      dbl("model_footprint_tolerance", &P::model_footprint_tolerance, "faces seen against a type's sides, metres"),
      dbl("model_connect_distance", &P::model_connect_distance,
          "neighbouring pixels farther apart (plus the pixel term) are not one surface, metres"),
      dbl("model_connect_pixels", &P::model_connect_pixels, "pixel spacings added to model_connect_distance"),
  };
  return list;
}

bool setTabletopParam(TabletopParams& params, const std::string& name, const std::string& value, std::string* error) {
  for (const auto& info : tabletopParamList()) {
    if (name != info.name) continue;
    const char* begin = value.c_str();
    char* end = nullptr;
    errno = 0;
    switch (info.kind) {
      case ParamInfo::DOUBLE: {
        const double v = std::strtod(begin, &end);
        if (value.empty() || *end != '\0' || errno != 0 || !std::isfinite(v)) {
          if (error) *error = name + ": expected a number, got '" + value + "'";
          return false;
        }
        params.*info.d = v;
        return true;
      }
      case ParamInfo::INT: {
        const long v = std::strtol(begin, &end, 10);
        if (value.empty() || *end != '\0' || errno != 0 || v < -2147483647L || v > 2147483647L) {
          if (error) *error = name + ": expected an integer, got '" + value + "'";
          return false;
        }
        params.*info.i = static_cast<int>(v);
        return true;
      }
      case ParamInfo::BOOL:
        if (value == "true" || value == "1") params.*info.b = true;
        else if (value == "false" || value == "0") params.*info.b = false;
        else {
          if (error) *error = name + ": expected true or false, got '" + value + "'";
          return false;
        }
        return true;
      case ParamInfo::STRING: params.*info.s = value; return true;
    }
  }
  if (error) *error = name + ": no such parameter";
  return false;
}

bool validateTabletopParams(const TabletopParams& p, std::string* error) {
  std::ostringstream os;
  auto range = [&](const char* lo, double a, const char* hi, double b) {
    if (a < b) return true;
    os << lo << " (" << a << ") must be less than " << hi << " (" << b << ")";
    return false;
  };
  auto positive = [&](const char* name, double v) {
    if (v > 0) return true;
    os << name << " must be positive, got " << v;
    return false;
  };
  auto atLeast = [&](const char* name, double v, double least) {
    if (v >= least) return true;
    os << name << " must be at least " << least << ", got " << v;
    return false;
  };
  const bool ok =
      range("crop_x_min", p.crop_x_min, "crop_x_max", p.crop_x_max) &&
      range("crop_y_min", p.crop_y_min, "crop_y_max", p.crop_y_max) &&
      range("crop_z_min", p.crop_z_min, "crop_z_max", p.crop_z_max) &&
      range("object_min_height", p.object_min_height, "object_max_height", p.object_max_height) &&
      atLeast("cluster_min_points", p.cluster_min_points, 1) &&
      atLeast("cluster_max_points", p.cluster_max_points, p.cluster_min_points) &&
      positive("plane_max_angle_deg", p.plane_max_angle_deg) &&
      positive("plane_inlier_distance", p.plane_inlier_distance) &&
      positive("plane_refine_distance", p.plane_refine_distance) &&
      positive("plane_sample_stride", p.plane_sample_stride) &&
      positive("plane_max_iterations", p.plane_max_iterations) && positive("table_min_points", p.table_min_points) &&
      positive("cluster_tolerance", p.cluster_tolerance) && atLeast("patch_block_pixels", p.patch_block_pixels, 2) &&
      atLeast("k_factor", p.k_factor, 0) && atLeast("min_segment_patches", p.min_segment_patches, 0) &&
      atLeast("box_trim_fraction", p.box_trim_fraction, 0) && atLeast("reference_width", p.reference_width, 0) &&
      positive("patch_cell_size", p.patch_cell_size) && positive("model_height_tolerance", p.model_height_tolerance) &&
      positive("model_footprint_tolerance", p.model_footprint_tolerance) &&
      positive("model_connect_distance", p.model_connect_distance) &&
      atLeast("model_connect_pixels", p.model_connect_pixels, 0) &&
      (p.clustering == "convex" || p.clustering == "euclidean" || p.clustering == "auto" ||
       (os << "clustering must be convex, euclidean or auto, got '" << p.clustering << "'", false));
  if (!ok) {
    if (error) *error = os.str();
    return false;
  }
  std::vector<ObjectModel> models;
  return parseObjectModels(p.object_models, &models, error);
}

}  // namespace perception
}  // namespace iropro
