// Building iropro/Landmark messages from C++ (perception's boxes, the planner's objects).
#pragma once

#include <string>

#include <iropro/Landmark.h>

namespace iropro {

// A box standing upright: centre, extents along its own axes, rotation about the vertical.
struct UprightBox {
  double cx = 0, cy = 0, cz = 0;
  double sx = 0, sy = 0, sz = 0;
  double yaw = 0;  // radians, about +z of the frame (REP 103: counter-clockwise seen from above)
};

// Wrap a yaw into (-pi/2, pi/2] by swapping the box's x and y extents: a box rotated by 90
// degrees is the same box, and one canonical form makes sizes comparable between frames.
UprightBox canonicalize(const UprightBox& box);

// A landmark message for an upright box in `frame`. kind is Landmark::KIND_OBJECT or
// Landmark::KIND_POSITION; colour components are 0..1.
Landmark makeLandmark(const std::string& name, const std::string& kind, const std::string& type, const UprightBox& box,
                      const std::string& frame, float r = 0.5f, float g = 0.5f, float b = 0.5f, uint32_t points = 0);

// Yaw of a landmark's orientation (rotation about z), from its quaternion.
double landmarkYaw(const Landmark& lm);

}  // namespace iropro
