// The pipeline on ray-cast scenes of the work cell: exact counts and sizes, organized and
// unorganized clouds, the camera's optical frame and clouds already in base (z up).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "iropro/perception/tabletop_segmenter.h"
#include "synthetic_scene.h"

using namespace iropro::perception;
using namespace iropro::perception::testing;

namespace {

// Footprint sides sorted (long, short) and height, for comparing boxes whatever their yaw.
Eigen::Vector3f dims(double sx, double sy, double sz) {
  return Eigen::Vector3f(static_cast<float>(std::max(sx, sy)), static_cast<float>(std::min(sx, sy)),
                         static_cast<float>(sz));
}

std::string describe(const SegmentationOutput& out) {
  std::ostringstream os;
  os << statusName(out.status) << ": " << out.message << "\n";
  for (const auto& o : out.objects)
    os << "  centre (" << o.box.cx << ", " << o.box.cy << ", " << o.box.cz << ") size " << o.box.sx << " x " << o.box.sy
       << " x " << o.box.sz << " yaw " << o.box.yaw << ", " << o.indices.size() << " points, on " << o.supported_by
       << "\n";
  return os.str();
}

// Each true box has exactly one found object within 2 cm of its centre, of its size within tol.
void expectObjects(const SegmentationOutput& out, const std::vector<SceneBox>& truth, float tol) {
  ASSERT_EQ(out.status, Status::OK) << describe(out);
  ASSERT_EQ(out.objects.size(), truth.size()) << describe(out);
  SCOPED_TRACE(describe(out));
  for (const auto& t : truth) {
    int hits = 0;
    for (const auto& o : out.objects) {
      const Eigen::Vector3f c(o.box.cx, o.box.cy, o.box.cz);
      if ((c - t.center).norm() > 0.02f) continue;
      ++hits;
      const Eigen::Vector3f want = dims(t.size.x(), t.size.y(), t.size.z());
      const Eigen::Vector3f got = dims(o.box.sx, o.box.sy, o.box.sz);
      EXPECT_NEAR(got.x(), want.x(), tol) << "long side of the box at " << t.center.transpose();
      EXPECT_NEAR(got.y(), want.y(), tol) << "short side of the box at " << t.center.transpose();
      EXPECT_NEAR(got.z(), want.z(), tol) << "height of the box at " << t.center.transpose();
      EXPECT_NEAR(o.box.cz, t.center.z(), tol);
    }
    EXPECT_EQ(hits, 1) << "box at " << t.center.transpose();
  }
}

std::vector<SceneBox> cellObjects() {
  // posA, posC, posB of config/workcell.yaml, one object type each, turned a little.
  return {cube(0.656f, -0.33f, 0.3f), baseBlock(0.656f, 0.25f, -0.2f), roof(0.76f, -0.01f, 0.6f)};
}

}  // namespace

TEST(SyntheticScenes, CellObjectsSeenByTheKinect) {
  const PinholeCamera cam;
  const auto truth = cellObjects();
  Cloud cloud = renderScene(truth, SceneTable(), cam);
  const SegmentationOutput out = TabletopSegmenter().segment(cloud, cam.opticalToBase());
  expectObjects(out, truth, 0.004f);
  EXPECT_NEAR(out.table.extent.cz, -0.18, 0.002);
  EXPECT_GT(out.table.normal.z(), 0.999f);
  for (const auto& o : out.objects) {
    EXPECT_EQ(o.supported_by, -1);
    EXPECT_FLOAT_EQ(o.bottom_height, 0.0f);
    EXPECT_TRUE(o.has_color);
  }
}

TEST(SyntheticScenes, YawOfAnObjectIsItsOwn) {
  const PinholeCamera cam;
  const std::vector<SceneBox> truth = {baseBlock(0.7f, 0.0f, 0.5f)};
  Cloud cloud = renderScene(truth, SceneTable(), cam);
  const SegmentationOutput out = TabletopSegmenter().segment(cloud, cam.opticalToBase());
  ASSERT_EQ(out.objects.size(), 1u) << out.message;
  const auto& box = out.objects[0].box;
  // 0.04 x 0.11 turned by 0.5 rad: canonical yaw in (-pi/4, pi/4] keeps x = 0.04.
  EXPECT_NEAR(box.yaw, 0.5, 0.03);
  EXPECT_NEAR(box.sx, 0.04, 0.004);
  EXPECT_NEAR(box.sy, 0.11, 0.004);
}

TEST(SyntheticScenes, QuarterResolutionCamera) {
  // 320x240: the point counts of the work cell's settings (for 640x480) scale with the frame.
  const PinholeCamera cam = PinholeCamera::scaled(320, 240);
  const auto truth = cellObjects();
  Cloud cloud = renderScene(truth, SceneTable(), cam);
  const SegmentationOutput out = TabletopSegmenter().segment(cloud, cam.opticalToBase());
  expectObjects(out, truth, 0.006f);
}

TEST(SyntheticScenes, QuarterResolutionHouse) {
  const PinholeCamera cam = PinholeCamera::scaled(320, 240);
  const float x = 0.70f, y = 0.05f;
  const std::vector<SceneBox> truth = {baseBlock(x, y, 0.0f), cube(x, y, 0.0f, -0.14f), roof(x, y, 0.0f, -0.09f)};
  Cloud cloud = renderScene(truth, SceneTable(), cam);
  const SegmentationOutput out = TabletopSegmenter().segment(cloud, cam.opticalToBase());
  ASSERT_EQ(out.objects.size(), 3u) << describe(out);
  int on_objects = 0;
  for (const auto& o : out.objects) on_objects += o.supported_by >= 0;
  EXPECT_EQ(on_objects, 2) << describe(out);
}

TEST(SyntheticScenes, HouseStackedOnPositionB) {
  // The thesis's house task: base, a cube on it, a roof on the cube. The roof hides the cube's
  // top but for a strip in front, so the cube's depth is only known to reach under the roof.
  const PinholeCamera cam;
  const float x = 0.70f, y = 0.05f;
  const std::vector<SceneBox> truth = {baseBlock(x, y, 0.0f), cube(x, y, 0.0f, -0.14f), roof(x, y, 0.0f, -0.09f)};
  Cloud cloud = renderScene(truth, SceneTable(), cam);
  const SegmentationOutput out = TabletopSegmenter().segment(cloud, cam.opticalToBase());
  ASSERT_EQ(out.objects.size(), 3u) << describe(out);
  SCOPED_TRACE(describe(out));
  // Bottom to top: base on the table, cube on the base, roof on the cube.
  std::vector<const DetectedObject*> by_height;
  for (const auto& o : out.objects) by_height.push_back(&o);
  std::sort(by_height.begin(), by_height.end(),
            [](const DetectedObject* a, const DetectedObject* b) { return a->box.cz < b->box.cz; });
  for (int k = 0; k < 3; ++k) {
    const DetectedObject& o = *by_height[k];
    const SceneBox& t = truth[k];
    EXPECT_NEAR(o.box.cz, t.center.z(), 0.004) << "object " << k;
    EXPECT_NEAR(o.box.sz, t.size.z(), 0.004) << "object " << k;
    const int below = k == 0 ? -1 : static_cast<int>(by_height[k - 1] - out.objects.data());
    EXPECT_EQ(o.supported_by, below) << "object " << k;
  }
  const Eigen::Vector3f base = dims(by_height[0]->box.sx, by_height[0]->box.sy, by_height[0]->box.sz);
  EXPECT_NEAR(base.x(), 0.11, 0.004);
  EXPECT_NEAR(base.y(), 0.04, 0.004);
  const Eigen::Vector3f roof_dims = dims(by_height[2]->box.sx, by_height[2]->box.sy, by_height[2]->box.sz);
  EXPECT_NEAR(roof_dims.x(), 0.067, 0.004);
  EXPECT_NEAR(roof_dims.y(), 0.04, 0.004);
  // The cube: its width is seen, its depth reaches at least under the roof.
  const Eigen::Vector3f cube_dims = dims(by_height[1]->box.sx, by_height[1]->box.sy, by_height[1]->box.sz);
  EXPECT_NEAR(cube_dims.x(), 0.066, 0.004);
  EXPECT_GE(cube_dims.y(), 0.04 + 0.013 - 0.004);
  EXPECT_LE(cube_dims.y(), 0.066 + 0.004);
}

TEST(SyntheticScenes, TouchingObjectsOfDifferentHeights) {
  // A cube against the long side of a base block: they touch along a face.
  const PinholeCamera cam;
  const std::vector<SceneBox> truth = {baseBlock(0.70f, 0.0f), cube(0.70f + 0.02f + 0.033f, 0.0f)};
  Cloud cloud = renderScene(truth, SceneTable(), cam);
  const SegmentationOutput out = TabletopSegmenter().segment(cloud, cam.opticalToBase());
  expectObjects(out, truth, 0.005f);
}

TEST(SyntheticScenes, NoisyDepth) {
  const PinholeCamera cam;
  const auto truth = cellObjects();
  Cloud cloud = renderScene(truth, SceneTable(), cam, /*depth_noise=*/0.0015f);
  const SegmentationOutput out = TabletopSegmenter().segment(cloud, cam.opticalToBase());
  expectObjects(out, truth, 0.01f);
}

TEST(SyntheticScenes, UnorganizedCloud) {
  const PinholeCamera cam;
  const auto truth = cellObjects();
  Cloud cloud = unorganized(renderScene(truth, SceneTable(), cam));
  ASSERT_EQ(cloud.height, 1u);
  const SegmentationOutput out = TabletopSegmenter().segment(cloud, cam.opticalToBase());
  expectObjects(out, truth, 0.004f);
}

TEST(SyntheticScenes, UnorganizedCloudConvexGrouping) {
  // Voxel patches instead of image blocks: a roof on a cube still comes apart at the seam.
  // (Pieces of one object seen on both sides of another are only joined in organized clouds.)
  const PinholeCamera cam;
  const std::vector<SceneBox> truth = {cube(0.68f, -0.1f, 0.2f), roof(0.68f, -0.1f, 0.2f, -0.13f),
                                       baseBlock(0.7f, 0.25f, -0.3f)};
  Cloud cloud = unorganized(renderScene(truth, SceneTable(), cam));
  cloud.sensor_origin_ = Eigen::Vector4f(0, 0, 0, 1);  // the camera, in the cloud's frame
  TabletopParams params;
  params.clustering = "convex";
  const SegmentationOutput out = TabletopSegmenter(params).segment(cloud, cam.opticalToBase());
  expectObjects(out, truth, 0.006f);
}

TEST(SyntheticScenes, CloudAlreadyInBase) {
  // The same scene with the points moved into base beforehand: z up, identity transform.
  const PinholeCamera cam;
  const auto truth = cellObjects();
  Cloud cloud = renderScene(truth, SceneTable(), cam);
  const Eigen::Isometry3f to_base = cam.opticalToBase();
  for (auto& p : cloud.points)
    if (std::isfinite(p.x)) p.getVector3fMap() = to_base * p.getVector3fMap();
  cloud.sensor_origin_.head<3>() = to_base.translation();
  const SegmentationOutput out = TabletopSegmenter().segment(cloud, Eigen::Isometry3f::Identity());
  expectObjects(out, truth, 0.004f);
}

TEST(SyntheticScenes, OrganizedFrameIsTransformedInPlace) {
  // The caller's cloud is the only copy: after segmenting it holds base-frame points.
  const PinholeCamera cam;
  Cloud cloud = renderScene(cellObjects(), SceneTable(), cam);
  const std::size_t before = cloud.size();
  const auto* data = cloud.points.data();
  const SegmentationOutput out = TabletopSegmenter().segment(cloud, cam.opticalToBase());
  ASSERT_EQ(out.status, Status::OK);
  EXPECT_EQ(cloud.size(), before);
  EXPECT_EQ(cloud.points.data(), data);
  EXPECT_EQ(cloud.width, 640u);
  for (const auto i : out.objects[0].indices) EXPECT_GT(cloud[i].z, -0.18f);
}

TEST(SyntheticScenes, RoofOnCube) {
  // The cube's top shows all round the roof: the two touch along a concave seam.
  const PinholeCamera cam;
  const std::vector<SceneBox> truth = {cube(0.68f, -0.1f, 0.2f), roof(0.68f, -0.1f, 0.2f, -0.13f)};
  Cloud cloud = renderScene(truth, SceneTable(), cam);
  const SegmentationOutput out = TabletopSegmenter().segment(cloud, cam.opticalToBase());
  expectObjects(out, truth, 0.005f);
}

TEST(SyntheticScenes, EuclideanGroupingMergesTouchingObjects) {
  // What the convex grouping is for: plain distance clustering sees one object.
  const PinholeCamera cam;
  const std::vector<SceneBox> truth = {cube(0.68f, -0.1f, 0.2f), roof(0.68f, -0.1f, 0.2f, -0.13f)};
  Cloud cloud = renderScene(truth, SceneTable(), cam);
  TabletopParams params;
  params.clustering = "euclidean";
  const SegmentationOutput out = TabletopSegmenter(params).segment(cloud, cam.opticalToBase());
  ASSERT_EQ(out.status, Status::OK);
  EXPECT_EQ(out.objects.size(), 1u);
}

TEST(SyntheticScenes, PclLccpGivesTheSameObjects) {
  // On shape alone (no colour), PCL's LCCPSegmentation and the inline criteria agree (the
  // recorded-cloud tests compare them on stacked boxes).
  const PinholeCamera cam;
  const std::vector<SceneBox> truth = cellObjects();
  Cloud a = renderScene(truth, SceneTable(), cam);
  Cloud b = a;
  TabletopParams params;
  params.color_threshold = 0.0;
  const SegmentationOutput direct = TabletopSegmenter(params).segment(a, cam.opticalToBase());
  params.use_pcl_lccp = true;
  const SegmentationOutput pcl = TabletopSegmenter(params).segment(b, cam.opticalToBase());
  expectObjects(direct, truth, 0.005f);
  expectObjects(pcl, truth, 0.005f);
}

TEST(SyntheticScenes, ColourOrKnownShapesSeparateWhatGenericShapeCannot) {
  // A cube standing against the back of a base block: seen from the camera, the cube shows a
  // centimetre above the base, too little for patches of 8 pixels; its red does not. Without
  // colour the generic stages see one object; the pile reading of the cell's known shapes (a
  // base's top and height, a cube's beside it) still finds both.
  const PinholeCamera cam;
  const std::vector<SceneBox> truth = {baseBlock(0.70f, 0.0f), cube(0.70f + 0.02f + 0.033f, 0.0f)};
  Cloud with_colour = renderScene(truth, SceneTable(), cam);
  Cloud without = with_colour;
  Cloud without_models = with_colour;
  const SegmentationOutput a = TabletopSegmenter().segment(with_colour, cam.opticalToBase());
  expectObjects(a, truth, 0.005f);
  const SegmentationOutput b = TabletopSegmenter().segment(without, cam.opticalToBase(), /*has_color=*/false);
  ASSERT_EQ(b.status, Status::OK);
  expectObjects(b, truth, 0.005f);
  TabletopParams generic;
  generic.object_models = "";
  const SegmentationOutput c =
      TabletopSegmenter(generic).segment(without_models, cam.opticalToBase(), /*has_color=*/false);
  ASSERT_EQ(c.status, Status::OK);
  EXPECT_EQ(c.objects.size(), 1u) << describe(c);
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
