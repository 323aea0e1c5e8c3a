// Reference boxes from per-point labels (the mOSD convention: object = label / 10, the table is
// 1-9, 0 invalid), boxed exactly as found objects are: the same candidate points (crop box,
// heights above the table, inside its outline), the same fitter, the same support rule. Sizes
// of found and labelled objects are then comparable, which the raw label boxes are not.
#pragma once

#include <cstdint>
#include <set>
#include <vector>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "iropro/perception/tabletop_segmenter.h"
#include "iropro/perception/types.h"

namespace iropro {
namespace perception {

struct LabelledObject {
  std::uint32_t id = 0;                  // label / 10
  std::set<std::uint32_t> label_values;  // its labels (several when it is seen in pieces)
  std::size_t labelled_points = 0;       // every point with one of them, finite or not
  DetectedObject object;                 // boxed from its candidate points (may have none)
};

// `cloud` is in base (after TabletopSegmenter::segment), `labels` has one label per point.
std::vector<LabelledObject> labelledObjects(const Cloud& cloud, const pcl::PointCloud<pcl::Label>& labels,
                                            const TableModel& table, const TabletopParams& params,
                                            bool has_color = true);

}  // namespace perception
}  // namespace iropro
