// A picture of a segmentation of an organized cloud: the camera image, dimmed, with the table
// tinted and each object painted in its own colour and outlined by its number. People check a
// segmentation faster by looking at this than by reading boxes.
#pragma once

#include <opencv2/core.hpp>

#include "iropro/perception/types.h"

namespace iropro {
namespace perception {

// BGR image of cloud.width x cloud.height (empty for an unorganized cloud).
cv::Mat drawSegmentation(const Cloud& cloud, const SegmentationOutput& out, bool has_color);

}  // namespace perception
}  // namespace iropro
