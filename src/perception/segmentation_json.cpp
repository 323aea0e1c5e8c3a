#include "iropro/perception/segmentation_json.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace iropro {
namespace perception {

std::string jsonString(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string jsonNumber(double value) {
  if (!std::isfinite(value)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", value);
  return buf;
}

namespace {

std::string triple(double a, double b, double c) {
  return "[" + jsonNumber(a) + ", " + jsonNumber(b) + ", " + jsonNumber(c) + "]";
}

}  // namespace

std::string objectToJson(const DetectedObject& o, const std::string& extra) {
  std::ostringstream os;
  os << "{\"center\": " << triple(o.box.cx, o.box.cy, o.box.cz)
     << ", \"size\": " << triple(o.box.sx, o.box.sy, o.box.sz) << ", \"yaw\": " << jsonNumber(o.box.yaw)
     << ", \"points\": " << o.indices.size() << ", \"top\": " << jsonNumber(o.top_height)
     << ", \"bottom\": " << jsonNumber(o.bottom_height) << ", \"supported_by\": " << o.supported_by;
  if (o.has_color) os << ", \"color\": " << triple(o.r, o.g, o.b);
  if (!o.type.empty()) os << ", \"type\": " << jsonString(o.type) << ", \"note\": " << jsonString(o.note);
  os << extra << "}";
  return os.str();
}

std::string segmentationToJson(const SegmentationOutput& out, const std::vector<std::string>& object_extras,
                               const std::string& extra_members) {
  std::ostringstream os;
  os << "{\"status\": " << jsonString(statusName(out.status)) << ", \"message\": " << jsonString(out.message)
     << ", \"table\": ";
  if (out.has_table) {
    const TableModel& t = out.table;
    os << "{\"center\": " << triple(t.extent.cx, t.extent.cy, t.extent.cz)
       << ", \"size\": " << triple(t.extent.sx, t.extent.sy, 0.0) << ", \"yaw\": " << jsonNumber(t.extent.yaw)
       << ", \"normal\": " << triple(t.normal.x(), t.normal.y(), t.normal.z()) << ", \"points\": " << t.inlier_count
       << "}";
  } else {
    os << "null";
  }
  os << ", \"objects\": [";
  for (std::size_t k = 0; k < out.objects.size(); ++k) {
    if (k) os << ", ";
    os << objectToJson(out.objects[k], k < object_extras.size() ? object_extras[k] : "");
  }
  os << "], \"seconds\": " << jsonNumber(out.seconds) << ", \"cpu_seconds\": " << jsonNumber(out.cpu_seconds)
     << ", \"stages\": {";
  for (std::size_t k = 0; k < out.stages.size(); ++k) {
    if (k) os << ", ";
    os << jsonString(out.stages[k].first) << ": " << jsonNumber(out.stages[k].second);
  }
  os << "}" << extra_members << "}";
  return os.str();
}

}  // namespace perception
}  // namespace iropro
