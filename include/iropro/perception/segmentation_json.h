// The one-line JSON that segment_pcd prints (the offline and benchmark interface):
//   {"status": "OK", "message": ..., "table": {...}, "objects": [{"center": [x, y, z],
//    "size": [dx, dy, dz], "yaw": rad, "points": n, ...}], "seconds": t, "stages": {...}}
#pragma once

#include <string>
#include <vector>

#include "iropro/perception/types.h"

namespace iropro {
namespace perception {

// Text helpers: a JSON string literal (escaped) and a number (finite, else null).
std::string jsonString(const std::string& text);
std::string jsonNumber(double value);

// One object as a JSON object; `extra` is appended inside the braces (", \"k\": v" pieces).
std::string objectToJson(const DetectedObject& object, const std::string& extra = "");

// The whole result. `object_extras[k]` (if given) is added to object k; `extra_members` is added
// at the end of the top-level object.
std::string segmentationToJson(const SegmentationOutput& out, const std::vector<std::string>& object_extras = {},
                               const std::string& extra_members = "");

}  // namespace perception
}  // namespace iropro
