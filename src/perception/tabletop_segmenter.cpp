#include "iropro/perception/tabletop_segmenter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <sstream>
#include <stdexcept>

#include "iropro/perception/horizontal_plane_finder.h"
#include "iropro/perception/object_grouping.h"
#include "iropro/perception/segment_refinement.h"
#include "iropro/perception/surface_patches.h"
#include "iropro/perception/table_model.h"
#include "iropro/perception/upright_box_fitter.h"

namespace iropro {
namespace perception {

const char* statusName(Status status) {
  switch (status) {
    case Status::OK: return "OK";
    case Status::NO_CLOUD: return "NO_CLOUD";
    case Status::EMPTY_CLOUD: return "EMPTY_CLOUD";
    case Status::NO_VALID_POINTS: return "NO_VALID_POINTS";
    case Status::NO_PLANE: return "NO_PLANE";
    case Status::NO_OBJECTS: return "NO_OBJECTS";
    case Status::TF_ERROR: return "TF_ERROR";
  }
  return "UNKNOWN";
}

namespace {

using Clock = std::chrono::steady_clock;

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

class StageClock {
 public:
  explicit StageClock(StageTimes& times)
      : times_(times), start_(Clock::now()), cpu_start_(threadCpuSeconds()), cpu_last_(cpu_start_) {}
  // Stages are timed in CPU time, so a profile taken on a busy machine still adds up.
  void mark(const char* stage) {
    const double now = threadCpuSeconds();
    times_.emplace_back(stage, now - cpu_last_);
    cpu_last_ = now;
  }
  double total() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  double cpu() const { return threadCpuSeconds() - cpu_start_; }

 private:
  StageTimes& times_;
  Clock::time_point start_;
  double cpu_start_, cpu_last_;
};

std::string format(const char* fmt, double a, double b = 0, double c = 0, double d = 0, double e = 0, double f = 0,
                   double g = 0) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), fmt, a, b, c, d, e, f, g);
  return buf;
}

}  // namespace

TabletopSegmenter::TabletopSegmenter(const TabletopParams& params) { setParams(params); }

void TabletopSegmenter::setParams(const TabletopParams& params) {
  std::string error;
  if (!validateTabletopParams(params, &error)) throw std::invalid_argument(error);
  params_ = params;
  parseObjectModels(params.object_models, &models_, &error);
}

SegmentationOutput TabletopSegmenter::segment(Cloud& cloud, const Eigen::Isometry3f& cloud_to_base, bool has_color,
                                              const std::vector<ExpectedObject>* prior) const {
  // Point counts, the patch size and the range term of the neighbour distance are set for a
  // frame `reference_width` wide; an organized cloud of another size (a 320x240 simulated
  // camera) gets them scaled to its pixel count and spacing.
  TabletopParams scaled = params_;
  if (params_.reference_width > 0 && cloud.isOrganized() && static_cast<int>(cloud.width) != params_.reference_width) {
    const double s = static_cast<double>(cloud.width) / params_.reference_width;
    auto count = [&](int n) { return std::max(1, static_cast<int>(std::lround(n * s * s))); };
    scaled.table_min_points = count(params_.table_min_points);
    scaled.cluster_min_points = count(params_.cluster_min_points);
    scaled.cluster_max_points = std::max(scaled.cluster_min_points, count(params_.cluster_max_points));
    scaled.stack_min_level_points = count(params_.stack_min_level_points);
    scaled.occlusion_min_face_points = count(params_.occlusion_min_face_points);
    scaled.patch_block_pixels = std::max(4, static_cast<int>(std::lround(params_.patch_block_pixels * s)));
    // Neighbouring pixels lie farther apart in a coarser image.
    scaled.cluster_tolerance_per_metre = params_.cluster_tolerance_per_metre / s;
  }
  const TabletopParams& p = scaled;
  SegmentationOutput out;
  StageClock clock(out.stages);
  auto finish = [&](Status status, const std::string& message) {
    out.status = status;
    out.message = message;
    out.seconds = clock.total();
    out.cpu_seconds = clock.cpu();
    return out;
  };

  if (cloud.empty()) return finish(Status::EMPTY_CLOUD, "the cloud has no points");

  // 1. Into base, in place, and the crop box, in one pass over the frame (a 640x480 cloud is
  // 300k points; touching them once instead of twice is a tenth of the frame budget).
  const Eigen::Vector3f viewpoint = cloud_to_base * cloud.sensor_origin_.head<3>();
  const Eigen::Matrix3f rotation = cloud_to_base.linear();
  const Eigen::Vector3f translation = cloud_to_base.translation();
  const bool identity = cloud_to_base.matrix().isIdentity(0.0f);
  const float x0 = static_cast<float>(p.crop_x_min), x1 = static_cast<float>(p.crop_x_max);
  const float y0 = static_cast<float>(p.crop_y_min), y1 = static_cast<float>(p.crop_y_max);
  const float z0 = static_cast<float>(p.crop_z_min), z1 = static_cast<float>(p.crop_z_max);
  pcl::Indices cropped;
  cropped.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    PointT& pt = cloud[i];
    if (!std::isfinite(pt.x) || !std::isfinite(pt.y) || !std::isfinite(pt.z)) continue;
    if (!identity) pt.getVector3fMap() = rotation * pt.getVector3fMap() + translation;
    if (pt.x < x0 || pt.x > x1 || pt.y < y0 || pt.y > y1 || pt.z < z0 || pt.z > z1) continue;
    cropped.push_back(static_cast<pcl::index_t>(i));
  }
  cloud.sensor_origin_.head<3>() = viewpoint;
  cloud.sensor_origin_.w() = 1.0f;
  cloud.sensor_orientation_ = Eigen::Quaternionf(rotation * cloud.sensor_orientation_);
  clock.mark("crop");
  if (cropped.empty()) {
    return finish(Status::NO_VALID_POINTS, format("none of the %.0f points is finite and inside the crop box "
                                                  "x [%.2f, %.2f] y [%.2f, %.2f] z [%.2f, %.2f] of base",
                                                  static_cast<double>(cloud.size()), p.crop_x_min, p.crop_x_max,
                                                  p.crop_y_min, p.crop_y_max, p.crop_z_min, p.crop_z_max));
  }

  // 3. The table plane.
  HorizontalPlaneFinder finder;
  finder.setMaxAngle(static_cast<float>(p.plane_max_angle_deg * M_PI / 180.0));
  finder.setInlierDistance(static_cast<float>(p.plane_inlier_distance));
  finder.setRefineDistance(static_cast<float>(p.plane_refine_distance));
  finder.setMinInliers(static_cast<std::size_t>(p.table_min_points));
  finder.setSampleStride(p.plane_sample_stride);
  finder.setMaxIterations(p.plane_max_iterations);
  PlaneFit plane;
  std::string why;
  const bool found = finder.find(cloud, cropped, plane, &why);
  clock.mark("plane");
  if (!found) return finish(Status::NO_PLANE, why);

  // 4. Its outline, and what stands on it.
  out.table = TableModelBuilder().build(cloud, plane);
  out.has_table = true;
  out.table_indices = std::move(plane.inliers);
  clock.mark("table");
  AboveTableSelector selector;
  selector.setMinHeight(static_cast<float>(p.object_min_height));
  selector.setMaxHeight(static_cast<float>(p.object_max_height));
  selector.setHullMargin(static_cast<float>(p.hull_margin));
  pcl::Indices above = selector.select(cloud, cropped, out.table);
  clock.mark("above");

  const std::string table_text =
      format("table at z=%.3f (%.0f points, %.2f x %.2f m)", out.table.extent.cz,
             static_cast<double>(out.table.inlier_count), out.table.extent.sx, out.table.extent.sy);
  if (above.empty()) return finish(Status::NO_OBJECTS, table_text + ", nothing on it");

  // 5. Objects of known types, read from their piles (organized clouds with object models);
  // what they do not explain goes on to the generic grouping.
  std::vector<DetectedObject> typed;
  if (!models_.empty() && cloud.isOrganized()) {
    PileInterpreter piles;
    piles.setModels(models_);
    piles.setHeightTolerance(static_cast<float>(p.model_height_tolerance));
    piles.setFootprintTolerance(static_cast<float>(p.model_footprint_tolerance));
    piles.setConnectDistance(static_cast<float>(p.model_connect_distance), static_cast<float>(p.model_connect_pixels));
    piles.setColorThreshold(has_color ? static_cast<float>(p.color_threshold) : 0.0f);
    piles.setMinPoints(static_cast<std::size_t>(p.cluster_min_points));
    piles.setTableSnapHeight(static_cast<float>(p.table_snap_height));
    piles.setPrior(prior);
    pcl::Indices rest;
    typed = piles.interpret(cloud, above, out.table, viewpoint, &rest);
    above.swap(rest);
    clock.mark("piles");
  }

  // 6. Other objects.
  // "auto": convexity needs normals turned towards a real viewpoint. An organized cloud always
  // has one (its sensor); an unorganized one only if its sensor origin is above the table (a
  // cloud saved in a world frame often carries the origin as its "sensor").
  const bool viewpoint_above = out.table.heightOf(viewpoint) > 0.1f;
  const bool convex = p.clustering == "convex" || (p.clustering == "auto" && (cloud.isOrganized() || viewpoint_above));
  std::vector<pcl::Indices> groups;
  if (above.empty()) {
    // every point explained by the object models
  } else if (convex) {
    PatchGraph graph;
    float patch_size;
    if (cloud.isOrganized()) {
      OrganizedPatchBuilder builder;
      builder.setBlockSize(p.patch_block_pixels);
      builder.setNeighbourDistance(static_cast<float>(p.cluster_tolerance));
      builder.setDistancePerMetre(static_cast<float>(p.cluster_tolerance_per_metre));
      builder.setViewpoint(viewpoint);
      builder.setColorThreshold(has_color ? static_cast<float>(p.color_threshold) : 0.0f);
      graph = builder.build(cloud, above);
      patch_size = static_cast<float>(p.patch_block_pixels) * 0.002f;  // ~2 mm per pixel at 1 m
    } else {
      VoxelPatchBuilder builder;
      builder.setCellSize(static_cast<float>(p.patch_cell_size));
      builder.setNeighbourDistance(static_cast<float>(p.cluster_tolerance));
      builder.setViewpoint(viewpoint);
      builder.setColorThreshold(has_color ? static_cast<float>(p.color_threshold) : 0.0f);
      graph = builder.build(cloud, above);
      patch_size = static_cast<float>(p.patch_cell_size);
    }
    clock.mark("patches");
    ConvexPatchGrouper grouper;
    grouper.setConcavityTolerance(static_cast<float>(p.concavity_tolerance_deg));
    grouper.setSmoothnessCheck(p.smoothness_check, patch_size, static_cast<float>(p.smoothness_threshold));
    grouper.setSanityCheck(p.sanity_check);
    grouper.setKFactor(p.k_factor);
    grouper.setUsePclLccp(p.use_pcl_lccp);
    grouper.setColorThreshold(has_color ? static_cast<float>(p.color_threshold) : 0.0f);
    grouper.setMinSegmentPatches(p.min_segment_patches);
    int count = 0;
    std::vector<int> group = grouper.group(graph, count);
    clock.mark("lccp");
    std::vector<std::pair<pcl::index_t, int>> moves;
    if (p.stack_split) {
      StackSplitter splitter;
      splitter.setStepHeight(static_cast<float>(p.stack_step_height));
      splitter.setMargin(static_cast<float>(p.stack_margin));
      splitter.setMinLevelPoints(static_cast<std::size_t>(p.stack_min_level_points));
      count = splitter.split(cloud, graph, out.table, group, count, &moves);
      clock.mark("stack_split");
    }
    if (p.occlusion_merge) {
      OcclusionMerger merger;
      merger.setMaxAngle(static_cast<float>(p.occlusion_max_angle_deg * M_PI / 180.0));
      merger.setMaxPlaneDistance(static_cast<float>(p.occlusion_max_distance));
      merger.setMinFacePoints(static_cast<std::size_t>(p.occlusion_min_face_points));
      count = merger.merge(cloud, graph, viewpoint, group, count);
      clock.mark("occlusion_merge");
    }
    if (p.container_merge) {
      ContainerMerger merger;
      merger.setMinConcavity(static_cast<float>(p.container_min_concavity));
      count = merger.merge(cloud, graph, out.table, group, count);
      clock.mark("container_merge");
    }
    if (p.absorb_fragments) {
      count = absorbFragments(graph, group, count, static_cast<std::size_t>(p.cluster_min_points),
                              has_color ? static_cast<float>(p.color_threshold) : 0.0f);
      clock.mark("absorb");
    }
    if (p.crease_refinement) {
      CreaseRefiner refiner;
      refiner.setColorThreshold(has_color ? static_cast<float>(p.color_threshold) : 0.0f);
      const auto seam = refiner.refine(cloud, graph, group);
      moves.insert(moves.end(), seam.begin(), seam.end());
      clock.mark("crease");
    }
    groups = pointsOfGroups(graph, group, count, moves);
  } else {
    EuclideanGrouper grouper;
    grouper.setTolerance(static_cast<float>(p.cluster_tolerance));
    groups = grouper.group(cloud, above);
  }
  clock.mark("grouping");

  // 7. Boxes of the groups of a plausible size.
  out.objects = std::move(typed);
  const std::size_t typed_count = out.objects.size();
  UprightBoxFitter fitter;
  fitter.setTrimFraction(static_cast<float>(p.box_trim_fraction));
  fitter.setTableSnapHeight(static_cast<float>(p.table_snap_height));
  fitter.setUseColor(has_color);
  std::size_t too_small = 0, too_large = 0;
  for (const auto& g : groups) {
    if (g.size() < static_cast<std::size_t>(p.cluster_min_points)) {
      ++too_small;
      continue;
    }
    if (g.size() > static_cast<std::size_t>(p.cluster_max_points)) {
      ++too_large;
      continue;
    }
    out.objects.push_back(fitter.fit(cloud, g, out.table));
  }
  PileInterpreter namer;
  namer.setModels(models_);
  SupportResolver support;
  support.setMinOverlap(static_cast<float>(p.support_min_overlap));
  support.setContactTolerance(static_cast<float>(p.support_contact_tolerance));
  support.setTableSnapHeight(static_cast<float>(p.table_snap_height));
  support.setGrowHidden(p.support_grow_hidden);
  std::vector<bool> seen_under(out.objects.size(), false);
  if (cloud.isOrganized()) {
    const FreeSpaceUnderTest under;
    for (std::size_t k = 0; k < out.objects.size(); ++k)
      seen_under[k] = under.seesUnder(cloud, out.objects[k], out.table);
  }
  support.resolve(out.objects, out.table, &seen_under);
  // A typed object whose carrier no model explained rests on the generic object under it.
  for (std::size_t k = 0; k < typed_count; ++k) {
    DetectedObject& o = out.objects[k];
    if (o.supported_by >= 0 || o.bottom_height <= 0.0f) continue;
    float best = p.support_contact_tolerance;
    for (std::size_t j = typed_count; j < out.objects.size(); ++j) {
      const DetectedObject& lower = out.objects[j];
      const float gap = std::fabs(lower.top_height - o.bottom_height);
      if (gap <= best && footprintOverlap(o.box, lower.box) > 0) {
        best = gap;
        o.supported_by = static_cast<int>(j);
      }
    }
  }
  if (!models_.empty())
    for (std::size_t k = typed_count; k < out.objects.size(); ++k) {
      out.objects[k].type = "unknown";
      out.objects[k].note = namer.unknownNote(out.objects[k].box);
    }
  // Left to right as the robot sees the table (+y is its left), so names are stable.
  std::vector<std::size_t> order(out.objects.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return out.objects[a].box.cy > out.objects[b].box.cy; });
  std::vector<int> new_index(order.size());
  std::vector<DetectedObject> sorted;
  sorted.reserve(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    new_index[order[k]] = static_cast<int>(k);
    sorted.push_back(std::move(out.objects[order[k]]));
  }
  for (auto& o : sorted)
    if (o.supported_by >= 0) o.supported_by = new_index[o.supported_by];
  out.objects = std::move(sorted);
  clock.mark("boxes");

  std::ostringstream summary;
  summary << table_text << ", " << out.objects.size() << " object" << (out.objects.size() == 1 ? "" : "s");
  if (too_small || too_large) {
    summary << " (ignored: " << too_small << " clusters under " << p.cluster_min_points << " points, " << too_large
            << " over " << p.cluster_max_points << ")";
  }
  if (out.objects.empty()) return finish(Status::NO_OBJECTS, summary.str());
  return finish(Status::OK, summary.str());
}

}  // namespace perception
}  // namespace iropro
