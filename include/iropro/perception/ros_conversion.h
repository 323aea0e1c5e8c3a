// The pipeline's output as ROS messages: the SegmentationResult the node serves and latches,
// and the rviz markers (a box and a label per object, the table as a thin slab).
#pragma once

#include <string>

#include <ros/time.h>
#include <visualization_msgs/MarkerArray.h>

#include <iropro/SegmentationResult.h>

#include "iropro/perception/types.h"

namespace iropro {
namespace perception {

// Objects are named obj1, obj2, ... (kind object, type "unknown": the teaching core decides
// types); the table is "table" (kind position: the surface things are put on).
SegmentationResult toMessage(const SegmentationOutput& out, const std::string& frame, const ros::Time& stamp);

// Markers for rviz in the result's frame; the first one deletes the previous frame's markers.
visualization_msgs::MarkerArray toMarkers(const SegmentationResult& result);

}  // namespace perception
}  // namespace iropro
