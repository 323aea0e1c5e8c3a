#include <cmath>

#include <gtest/gtest.h>

#include "iropro/common/landmark.h"

using iropro::UprightBox;

TEST(Landmark, CarriesTheBoxAndAUnitQuaternion) {
  UprightBox box;
  box.cx = 0.656;
  box.cy = -0.33;
  box.cz = -0.155;
  box.sx = 0.04;
  box.sy = 0.11;
  box.sz = 0.04;
  box.yaw = 0.3;
  iropro::Landmark lm =
      iropro::makeLandmark("obj1", iropro::Landmark::KIND_OBJECT, "base", box, "base", 0.2f, 0.4f, 0.85f, 1234);
  EXPECT_EQ(lm.kind, "object");
  EXPECT_EQ(lm.pose.header.frame_id, "base");
  EXPECT_DOUBLE_EQ(lm.pose.pose.position.x, 0.656);
  EXPECT_DOUBLE_EQ(lm.size.y, 0.11);
  EXPECT_EQ(lm.point_count, 1234u);
  const auto& q = lm.pose.pose.orientation;
  EXPECT_NEAR(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, 1e-12);
  EXPECT_NEAR(q.z, std::sin(0.15), 1e-12);
  EXPECT_NEAR(iropro::landmarkYaw(lm), 0.3, 1e-12);
}

TEST(Landmark, CanonicalYawSwapsExtentsPastFortyFiveDegrees) {
  UprightBox box;
  box.sx = 0.04;
  box.sy = 0.11;
  box.sz = 0.04;
  box.yaw = M_PI / 2 + 0.1;  // the same box as yaw 0.1 with x and y swapped
  UprightBox c = iropro::canonicalize(box);
  EXPECT_NEAR(c.yaw, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(c.sx, 0.11);
  EXPECT_DOUBLE_EQ(c.sy, 0.04);
  box.yaw = -3.0;  // -3.0 + pi = 0.1416: no swap needed
  c = iropro::canonicalize(box);
  EXPECT_NEAR(c.yaw, -3.0 + M_PI, 1e-12);
  EXPECT_DOUBLE_EQ(c.sx, 0.04);
  box.yaw = M_PI / 4 + 1e-9;
  c = iropro::canonicalize(box);
  EXPECT_LE(c.yaw, M_PI / 4);
  EXPECT_GT(c.yaw, -M_PI / 4 - 1e-12);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
