#include "iropro/perception/ros_conversion.h"

#include <cstdio>

namespace iropro {
namespace perception {

SegmentationResult toMessage(const SegmentationOutput& out, const std::string& frame, const ros::Time& stamp) {
  SegmentationResult msg;
  msg.header.frame_id = frame;
  msg.header.stamp = stamp;
  msg.status = static_cast<std::uint8_t>(out.status);
  msg.message = out.message;
  msg.seconds = out.seconds;
  if (out.has_table) {
    msg.table = makeLandmark("table", Landmark::KIND_POSITION, "position", out.table.extent, frame, 0.6f, 0.6f, 0.6f,
                             static_cast<std::uint32_t>(out.table.inlier_count));
  } else {
    msg.table.name = "table";
    msg.table.kind = Landmark::KIND_POSITION;
    msg.table.type = "position";
    msg.table.pose.header.frame_id = frame;
    msg.table.pose.pose.orientation.w = 1.0;
  }
  msg.table.pose.header.stamp = stamp;
  for (std::size_t k = 0; k < out.objects.size(); ++k) {
    const DetectedObject& o = out.objects[k];
    Landmark lm =
        makeLandmark("obj" + std::to_string(k + 1), Landmark::KIND_OBJECT, o.type.empty() ? "unknown" : o.type, o.box,
                     frame, o.r, o.g, o.b, static_cast<std::uint32_t>(o.indices.size()));
    lm.pose.header.stamp = stamp;
    msg.objects.push_back(lm);
    msg.supported_by.push_back(o.supported_by);
    msg.notes.push_back(o.note);
  }
  return msg;
}

visualization_msgs::MarkerArray toMarkers(const SegmentationResult& result) {
  visualization_msgs::MarkerArray array;
  visualization_msgs::Marker clear;
  clear.header = result.header;
  clear.action = visualization_msgs::Marker::DELETEALL;
  array.markers.push_back(clear);

  auto base = [&](const std::string& ns, int id, int type) {
    visualization_msgs::Marker m;
    m.header = result.header;
    m.ns = ns;
    m.id = id;
    m.type = type;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    return m;
  };
  const bool has_table = result.table.size.x > 0 && result.table.size.y > 0;
  if (has_table) {
    visualization_msgs::Marker t = base("table", 0, visualization_msgs::Marker::CUBE);
    t.pose = result.table.pose.pose;
    t.pose.position.z -= 0.005;  // a slab just under the surface, so objects stand on it
    t.scale.x = result.table.size.x;
    t.scale.y = result.table.size.y;
    t.scale.z = 0.01;
    t.color.r = 0.55f;
    t.color.g = 0.45f;
    t.color.b = 0.35f;
    t.color.a = 0.4f;
    array.markers.push_back(t);
  }
  for (std::size_t k = 0; k < result.objects.size(); ++k) {
    const Landmark& o = result.objects[k];
    visualization_msgs::Marker box = base("objects", static_cast<int>(k), visualization_msgs::Marker::CUBE);
    box.pose = o.pose.pose;
    box.scale = o.size;
    box.color = o.color;
    box.color.a = 0.7f;
    array.markers.push_back(box);

    visualization_msgs::Marker label =
        base("labels", static_cast<int>(k), visualization_msgs::Marker::TEXT_VIEW_FACING);
    label.pose.position = o.pose.pose.position;
    label.pose.position.z += 0.5 * o.size.z + 0.03;
    label.scale.z = 0.03;
    label.color.r = label.color.g = label.color.b = 1.0f;
    label.color.a = 1.0f;
    char text[96];
    std::snprintf(text, sizeof(text), "%s %.1fx%.1fx%.1f cm", o.name.c_str(), o.size.x * 100, o.size.y * 100,
                  o.size.z * 100);
    label.text = text;
    array.markers.push_back(label);
  }
  return array;
}

}  // namespace perception
}  // namespace iropro
