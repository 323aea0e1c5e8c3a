#include "iropro/perception/labelled_objects.h"

#include <cmath>
#include <map>

#include "iropro/perception/table_model.h"
#include "iropro/perception/upright_box_fitter.h"

namespace iropro {
namespace perception {

std::vector<LabelledObject> labelledObjects(const Cloud& cloud, const pcl::PointCloud<pcl::Label>& labels,
                                            const TableModel& table, const TabletopParams& params, bool has_color) {
  std::map<std::uint32_t, LabelledObject> by_id;
  std::map<std::uint32_t, pcl::Indices> candidates;
  const std::size_t n = std::min(cloud.size(), labels.size());
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t l = labels[i].label;
    if (l < 20) continue;
    LabelledObject& o = by_id[l / 10];
    o.id = l / 10;
    o.label_values.insert(l);
    ++o.labelled_points;
    const auto& p = cloud[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    if (p.x < params.crop_x_min || p.x > params.crop_x_max || p.y < params.crop_y_min || p.y > params.crop_y_max ||
        p.z < params.crop_z_min || p.z > params.crop_z_max)
      continue;
    candidates[l / 10].push_back(static_cast<pcl::index_t>(i));
  }
  AboveTableSelector selector;
  selector.setMinHeight(static_cast<float>(params.object_min_height));
  selector.setMaxHeight(static_cast<float>(params.object_max_height));
  selector.setHullMargin(static_cast<float>(params.hull_margin));
  UprightBoxFitter fitter;
  fitter.setTrimFraction(static_cast<float>(params.box_trim_fraction));
  fitter.setTableSnapHeight(static_cast<float>(params.table_snap_height));
  fitter.setUseColor(has_color);
  std::vector<LabelledObject> out;
  std::vector<DetectedObject> boxes;
  for (auto& kv : by_id) {
    kv.second.object = fitter.fit(cloud, selector.select(cloud, candidates[kv.first], table), table);
    out.push_back(kv.second);
    boxes.push_back(kv.second.object);
  }
  SupportResolver support;
  support.setMinOverlap(static_cast<float>(params.support_min_overlap));
  support.setContactTolerance(static_cast<float>(params.support_contact_tolerance));
  support.setTableSnapHeight(static_cast<float>(params.table_snap_height));
  support.setGrowHidden(params.support_grow_hidden);
  support.resolve(boxes, table);
  for (std::size_t k = 0; k < out.size(); ++k) out[k].object = boxes[k];
  return out;
}

}  // namespace perception
}  // namespace iropro
