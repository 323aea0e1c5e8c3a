// The pipeline on recorded Kinect clouds with labels (mOSD, test/data/clouds): the object count
// equals the labelled count and matched box sizes are within 1 cm of the labelled points' boxes
// (fitted the same way). The targets of issue 5 on box and stacked-box scenes, held here.
#include <algorithm>
#include <array>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>

#include "iropro/perception/labelled_objects.h"
#include "iropro/perception/params_file.h"
#include "iropro/perception/table_leveler.h"
#include "iropro/perception/tabletop_segmenter.h"

using namespace iropro::perception;

namespace {

struct Recorded {
  Cloud cloud;
  pcl::PointCloud<pcl::Label> labels;
  SegmentationOutput out;
  std::vector<LabelledObject> truth;
};

TabletopParams mosdParams() {
  TabletopParams p;
  std::string error;
  EXPECT_TRUE(loadTabletopParamsFile(std::string(IROPRO_CONFIG_DIR) + "/perception_mosd.yaml", p, &error)) << error;
  return p;
}

Recorded segmentFile(const std::string& name, const TabletopParams& params) {
  Recorded r;
  const std::string path = std::string(IROPRO_TEST_DATA_DIR) + "/" + name;
  pcl::PCLPointCloud2 blob;
  EXPECT_EQ(pcl::io::loadPCDFile(path, blob), 0) << path;
  pcl::fromPCLPointCloud2(blob, r.cloud);
  pcl::fromPCLPointCloud2(blob, r.labels);
  Eigen::Isometry3f to_level;
  std::string why;
  EXPECT_TRUE(TableLeveler().estimate(r.cloud, to_level, &why)) << why;
  r.out = TabletopSegmenter(params).segment(r.cloud, to_level);
  r.truth = labelledObjects(r.cloud, r.labels, r.out.table, params);
  return r;
}

// Sides of the footprint (long, short) and the height.
std::array<double, 3> dims(const DetectedObject& o) {
  return {std::max(o.box.sx, o.box.sy), std::min(o.box.sx, o.box.sy), o.box.sz};
}

// For every labelled object with points: the found object holding most of them, if each
// holds more than half of the other's points; the largest size difference then.
void expectCountAndSizes(const Recorded& r, double tolerance) {
  std::ostringstream found;
  for (const auto& o : r.out.objects) {
    const auto d = dims(o);
    found << "  " << o.indices.size() << " points, " << d[0] << " x " << d[1] << " x " << d[2] << "\n";
  }
  ASSERT_EQ(r.out.status, Status::OK) << r.out.message;
  ASSERT_EQ(r.out.objects.size(), r.truth.size()) << found.str();
  for (const auto& t : r.truth) {
    const std::size_t n = t.object.indices.size();
    if (n == 0) continue;
    std::size_t best = 0, best_overlap = 0;
    for (std::size_t k = 0; k < r.out.objects.size(); ++k) {
      std::size_t overlap = 0;
      for (const auto i : r.out.objects[k].indices) overlap += r.labels[i].label / 10 == t.id;
      if (overlap > best_overlap) {
        best = k;
        best_overlap = overlap;
      }
    }
    const DetectedObject& o = r.out.objects[best];
    ASSERT_GT(2 * best_overlap, n) << "labelled object " << t.id << " is not found\n" << found.str();
    ASSERT_GT(2 * best_overlap, o.indices.size()) << "labelled object " << t.id << " is merged\n" << found.str();
    const auto a = dims(o), b = dims(t.object);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], tolerance) << "labelled object " << t.id << ", dimension " << k;
  }
}

}  // namespace

TEST(RecordedClouds, BoxesOneBehindAnother) { expectCountAndSizes(segmentFile("learn0.pcd", mosdParams()), 0.01); }
TEST(RecordedClouds, BoxesTouching) { expectCountAndSizes(segmentFile("test6.pcd", mosdParams()), 0.01); }
TEST(RecordedClouds, StackedFlush) { expectCountAndSizes(segmentFile("learn20.pcd", mosdParams()), 0.01); }
TEST(RecordedClouds, StackedTwoOnOne) { expectCountAndSizes(segmentFile("test16.pcd", mosdParams()), 0.01); }
TEST(RecordedClouds, StackedThreeLayers) { expectCountAndSizes(segmentFile("test22.pcd", mosdParams()), 0.01); }
TEST(RecordedClouds, OccludedInTwoPieces) { expectCountAndSizes(segmentFile("test26.pcd", mosdParams()), 0.01); }

TEST(RecordedClouds, StackedObjectsRestOnTheirSupport) {
  // test16, a tower: a flat box on the table, a thin box standing on it, a box lying across
  // the thin one's top. Each rests on the one below, and its height is its own.
  const Recorded r = segmentFile("test16.pcd", mosdParams());
  ASSERT_EQ(r.out.objects.size(), 3u);
  std::vector<const DetectedObject*> by_top;
  for (const auto& o : r.out.objects) by_top.push_back(&o);
  std::sort(by_top.begin(), by_top.end(),
            [](const DetectedObject* a, const DetectedObject* b) { return a->top_height < b->top_height; });
  auto index = [&](const DetectedObject* o) { return static_cast<int>(o - r.out.objects.data()); };
  EXPECT_EQ(by_top[0]->supported_by, -1);
  EXPECT_EQ(by_top[1]->supported_by, index(by_top[0]));
  EXPECT_EQ(by_top[2]->supported_by, index(by_top[1]));
  EXPECT_NEAR(by_top[2]->bottom_height, by_top[1]->top_height, 1e-6);
  EXPECT_LT(by_top[2]->box.sz, 0.12);  // the lying box, not a 30 cm column
}

TEST(RecordedClouds, EuclideanClusteringMergesTheStacks) {
  // The reason for the convex grouping: distance alone puts stacked boxes in one cluster.
  TabletopParams p = mosdParams();
  p.clustering = "euclidean";
  for (const char* name : {"learn20.pcd", "test16.pcd"}) {
    const Recorded r = segmentFile(name, p);
    EXPECT_EQ(r.out.objects.size(), 1u) << name;
  }
}

TEST(RecordedClouds, PclLccpAgreesOnStackedBoxes) {
  TabletopParams p = mosdParams();
  p.use_pcl_lccp = true;
  expectCountAndSizes(segmentFile("test16.pcd", p), 0.01);
}

TEST(RecordedClouds, CylindersAndCups) {
  // Cups (whose insides are concave) and a can on a tin: the labelled five, not their parts.
  const Recorded r = segmentFile("test34.pcd", mosdParams());
  ASSERT_EQ(r.out.status, Status::OK) << r.out.message;
  EXPECT_EQ(r.out.objects.size(), r.truth.size());
}

TEST(RecordedClouds, ZUpUnorganizedSparseCloud) {
  // ROS-Industrial's table.pcd: z up, 1 cm thinned, no labels; about five objects stand 17-29
  // cm tall on a table at z = 0.03, the rest is flat clutter at the border.
  TabletopParams p;
  std::string error;
  ASSERT_TRUE(loadTabletopParamsFile(std::string(IROPRO_CONFIG_DIR) + "/perception_sparse_zup.yaml", p, &error))
      << error;
  Cloud cloud;
  ASSERT_EQ(pcl::io::loadPCDFile(std::string(IROPRO_TEST_DATA_DIR) + "/table.pcd", cloud), 0);
  EXPECT_EQ(cloud.height, 1u);
  const SegmentationOutput out = TabletopSegmenter(p).segment(cloud, Eigen::Isometry3f::Identity());
  ASSERT_EQ(out.status, Status::OK) << out.message;
  EXPECT_NEAR(out.table.extent.cz, 0.032, 0.005);
  EXPECT_GT(out.table.normal.z(), 0.999f);
  int tall = 0;
  for (const auto& o : out.objects) tall += o.top_height > 0.15f;
  EXPECT_EQ(tall, 5);
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
