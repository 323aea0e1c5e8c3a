// Bad input never crashes or hangs the pipeline: each case ends in a status that says what went
// wrong. Also the settings' own errors (names, values, files) and the message/JSON conversions.
#include <cstdio>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "iropro/perception/params_file.h"
#include "iropro/perception/ros_conversion.h"
#include "iropro/perception/segmentation_json.h"
#include "iropro/perception/table_leveler.h"
#include "iropro/perception/tabletop_segmenter.h"
#include "synthetic_scene.h"

using namespace iropro::perception;
using namespace iropro::perception::testing;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

SegmentationOutput run(Cloud cloud, const TabletopParams& params = TabletopParams()) {
  return TabletopSegmenter(params).segment(cloud, PinholeCamera().opticalToBase());
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string writeTemp(const std::string& text) {
  char name[] = "/tmp/iropro-perception-test-XXXXXX";
  const int fd = mkstemp(name);
  if (fd >= 0) close(fd);
  std::ofstream(name) << text;
  return name;
}

}  // namespace

TEST(BadInput, EmptyCloud) {
  const SegmentationOutput out = run(Cloud());
  EXPECT_EQ(out.status, Status::EMPTY_CLOUD);
  EXPECT_TRUE(contains(out.message, "no points")) << out.message;
  EXPECT_FALSE(out.has_table);
}

TEST(BadInput, AllNaNOrganized) {
  Cloud cloud(640, 480);
  for (auto& p : cloud.points) p.x = p.y = p.z = kNaN;
  const SegmentationOutput out = run(cloud);
  EXPECT_EQ(out.status, Status::NO_VALID_POINTS);
  EXPECT_TRUE(contains(out.message, "crop box")) << out.message;
}

TEST(BadInput, InfiniteAndNaNPointsAreSkipped) {
  Cloud cloud = renderScene({cube(0.7f, 0.0f)}, SceneTable(), PinholeCamera());
  for (std::size_t i = 0; i < cloud.size(); i += 7) cloud[i].z = std::numeric_limits<float>::infinity();
  for (std::size_t i = 3; i < cloud.size(); i += 11) cloud[i].y = kNaN;
  const SegmentationOutput out = run(cloud);
  EXPECT_EQ(out.status, Status::OK) << out.message;
  EXPECT_EQ(out.objects.size(), 1u);
}

TEST(BadInput, EverythingOutsideTheCropBox) {
  TabletopParams params;
  params.crop_z_min = 1.0;  // far above the table
  const SegmentationOutput out = run(renderScene({cube(0.7f, 0.0f)}, SceneTable(), PinholeCamera()), params);
  EXPECT_EQ(out.status, Status::NO_VALID_POINTS);
  EXPECT_TRUE(contains(out.message, "z [1.00, 2.00]")) << out.message;
}

TEST(BadInput, NoHorizontalPlane) {
  // No table: a wall across the view.
  SceneTable no_table;
  no_table.present = false;
  const SceneBox wall{Eigen::Vector3f(0.9f, 0.0f, 0.0f), Eigen::Vector3f(0.02f, 1.3f, 1.2f), 0.0f};
  const SegmentationOutput out = run(renderScene({wall}, no_table, PinholeCamera()));
  EXPECT_EQ(out.status, Status::NO_PLANE);
  EXPECT_TRUE(contains(out.message, "plane")) << out.message;
  EXPECT_FALSE(out.has_table);
}

TEST(BadInput, TableTiltedBeyondTheAngle) {
  // The camera is pitched 20 degrees more than its nominal mount says.
  PinholeCamera real;
  real.pitch += 0.35f;
  Cloud cloud = renderScene({cube(0.7f, 0.0f)}, SceneTable(), real);
  const SegmentationOutput out = TabletopSegmenter().segment(cloud, PinholeCamera().opticalToBase());
  EXPECT_EQ(out.status, Status::NO_PLANE) << out.message;
}

TEST(BadInput, TableTooSmall) {
  SceneTable small;
  small.x_min = 0.6f;
  small.x_max = 0.7f;
  small.y_min = -0.05f;
  small.y_max = 0.05f;
  const SegmentationOutput out = run(renderScene({}, small, PinholeCamera()));
  EXPECT_EQ(out.status, Status::NO_PLANE);
  EXPECT_TRUE(contains(out.message, "fewer than the 5000")) << out.message;
}

TEST(BadInput, PlaneWithNothingOnIt) {
  const SegmentationOutput out = run(renderScene({}, SceneTable(), PinholeCamera()));
  EXPECT_EQ(out.status, Status::NO_OBJECTS);
  EXPECT_TRUE(out.has_table);
  EXPECT_NEAR(out.table.extent.cz, -0.18, 0.002);
  EXPECT_TRUE(contains(out.message, "nothing on it")) << out.message;
  EXPECT_TRUE(out.objects.empty());
}

TEST(BadInput, OnlyObjectsTooLargeToBeObjects) {
  // the size limit of the generic grouping (objects of the cell's known shapes are read by
  // their models, whatever their point count: the cell's models are off here)
  TabletopParams params;
  params.cluster_max_points = 200;
  params.object_models = "";
  const SegmentationOutput out = run(renderScene({cube(0.7f, 0.0f)}, SceneTable(), PinholeCamera()), params);
  EXPECT_EQ(out.status, Status::NO_OBJECTS);
  EXPECT_TRUE(contains(out.message, "over 200")) << out.message;
}

TEST(BadInput, UnorganizedAllNaN) {
  Cloud cloud;
  for (int k = 0; k < 1000; ++k) {
    PointT p;
    p.x = p.y = p.z = kNaN;
    cloud.push_back(p);
  }
  EXPECT_EQ(run(cloud).status, Status::NO_VALID_POINTS);
}

TEST(BadInput, LevelerWithoutAPlane) {
  // A camera looking level at a wall: nothing within 60 degrees of its up direction.
  SceneTable no_table;
  no_table.present = false;
  PinholeCamera level;
  level.pitch = 0.0f;
  const SceneBox wall{Eigen::Vector3f(1.2f, 0.0f, 0.775f), Eigen::Vector3f(0.02f, 3.0f, 3.0f), 0.0f};
  const Cloud cloud = renderScene({wall}, no_table, level);
  Eigen::Isometry3f t;
  std::string why;
  TableLeveler leveler;
  EXPECT_FALSE(leveler.estimate(cloud, t, &why));
  EXPECT_TRUE(contains(why, "cannot level")) << why;
}

TEST(Leveler, PutsTheTableAtZeroWithZUp) {
  const PinholeCamera cam;
  Cloud cloud = renderScene({cube(0.7f, 0.0f)}, SceneTable(), cam);
  Eigen::Isometry3f to_level;
  ASSERT_TRUE(TableLeveler().estimate(cloud, to_level));
  TabletopParams params;
  params.crop_x_min = -3;
  params.crop_x_max = 3;
  params.crop_y_min = -3;
  params.crop_y_max = 3;
  params.crop_z_min = -1;
  const SegmentationOutput out = TabletopSegmenter(params).segment(cloud, to_level);
  ASSERT_EQ(out.status, Status::OK) << out.message;
  EXPECT_NEAR(out.table.extent.cz, 0.0, 0.002);
  EXPECT_GT(out.table.normal.z(), 0.9999f);
  ASSERT_EQ(out.objects.size(), 1u);
  EXPECT_NEAR(out.objects[0].box.sz, 0.05, 0.003);
  // The camera is above the origin: the sensor ends up on the z axis, 0.955 m up.
  EXPECT_NEAR(cloud.sensor_origin_.x(), 0.0, 1e-3);
  EXPECT_NEAR(cloud.sensor_origin_.z(), 0.775 + 0.18, 0.003);
}

TEST(Params, TextValuesAreChecked) {
  TabletopParams p;
  std::string error;
  EXPECT_TRUE(setTabletopParam(p, "cluster_tolerance", "0.02", &error));
  EXPECT_DOUBLE_EQ(p.cluster_tolerance, 0.02);
  EXPECT_TRUE(setTabletopParam(p, "stack_split", "false", &error));
  EXPECT_FALSE(p.stack_split);
  EXPECT_FALSE(setTabletopParam(p, "cluster_tolerance", "two", &error));
  EXPECT_EQ(error, "cluster_tolerance: expected a number, got 'two'");
  EXPECT_FALSE(setTabletopParam(p, "table_min_points", "5e3", &error));
  EXPECT_TRUE(contains(error, "expected an integer")) << error;
  EXPECT_FALSE(setTabletopParam(p, "stack_split", "yes", &error));
  EXPECT_TRUE(contains(error, "true or false")) << error;
  EXPECT_FALSE(setTabletopParam(p, "cluster_tolerence", "0.01", &error));
  EXPECT_EQ(error, "cluster_tolerence: no such parameter");
}

TEST(Params, RelationsAreValidated) {
  TabletopParams p;
  std::string error;
  EXPECT_TRUE(validateTabletopParams(p, &error)) << error;
  p.crop_x_min = 2.0;
  EXPECT_FALSE(validateTabletopParams(p, &error));
  EXPECT_TRUE(contains(error, "crop_x_min (2) must be less than crop_x_max (1)")) << error;
  p = TabletopParams();
  p.clustering = "kmeans";
  EXPECT_FALSE(validateTabletopParams(p, &error));
  EXPECT_TRUE(contains(error, "kmeans")) << error;
  EXPECT_THROW(TabletopSegmenter{p}, std::invalid_argument);
}

TEST(Params, FileErrorsNameFileLineAndField) {
  TabletopParams p;
  std::string error;
  EXPECT_FALSE(loadTabletopParamsFile("/nonexistent/perception.yaml", p, &error));
  EXPECT_EQ(error, "/nonexistent/perception.yaml: cannot open the file");

  const std::string unknown = writeTemp("cluster_tolerance: 0.02\nplane_angle: 5\n");
  EXPECT_FALSE(loadTabletopParamsFile(unknown, p, &error));
  EXPECT_EQ(error, unknown + ":2: plane_angle: no such parameter");

  const std::string bad_value = writeTemp("# settings\ntable_min_points: many\n");
  EXPECT_FALSE(loadTabletopParamsFile(bad_value, p, &error));
  EXPECT_EQ(error, bad_value + ":2: table_min_points: expected an integer, got 'many'");

  const std::string bad_yaml = writeTemp("cluster_tolerance: [0.02\n");
  EXPECT_FALSE(loadTabletopParamsFile(bad_yaml, p, &error));
  EXPECT_TRUE(contains(error, bad_yaml + ":")) << error;

  const std::string nested = writeTemp("crop_box:\n  x: [0, 1]\n");
  EXPECT_FALSE(loadTabletopParamsFile(nested, p, &error));
  EXPECT_EQ(error, nested + ":1: crop_box: expected a single value");

  // A failed load changes nothing; a good one applies every pair.
  EXPECT_DOUBLE_EQ(p.cluster_tolerance, 0.01);
  const std::string good = writeTemp("cluster_tolerance: 0.02\nstack_split: false\n");
  EXPECT_TRUE(loadTabletopParamsFile(good, p, &error)) << error;
  EXPECT_DOUBLE_EQ(p.cluster_tolerance, 0.02);
  EXPECT_FALSE(p.stack_split);
  for (const auto& f : {unknown, bad_value, bad_yaml, nested, good}) std::remove(f.c_str());
}

TEST(Params, ShippedFilesLoad) {
  for (const char* name : {"perception_mosd.yaml", "perception_sparse_zup.yaml"}) {
    TabletopParams p;
    std::string error;
    EXPECT_TRUE(loadTabletopParamsFile(std::string(IROPRO_CONFIG_DIR) + "/" + name, p, &error)) << error;
  }
}

TEST(Conversion, JsonIsEscapedAndNumbersAreFinite) {
  SegmentationOutput out;
  out.status = Status::NO_PLANE;
  out.message = "a \"quoted\"\nline";
  out.seconds = std::numeric_limits<double>::quiet_NaN();
  const std::string json = segmentationToJson(out);
  EXPECT_TRUE(contains(json, "\"status\": \"NO_PLANE\"")) << json;
  EXPECT_TRUE(contains(json, "a \\\"quoted\\\"\\nline")) << json;
  EXPECT_TRUE(contains(json, "\"seconds\": null")) << json;
  EXPECT_TRUE(contains(json, "\"table\": null")) << json;
}

TEST(Conversion, MessageAndMarkers) {
  const PinholeCamera cam;
  Cloud cloud = renderScene({cube(0.656f, -0.33f), baseBlock(0.656f, 0.25f)}, SceneTable(), cam);
  const SegmentationOutput out = TabletopSegmenter().segment(cloud, cam.opticalToBase());
  ASSERT_EQ(out.status, Status::OK) << out.message;
  const iropro::SegmentationResult msg = toMessage(out, "base", ros::Time(12.5));
  EXPECT_EQ(msg.status, iropro::SegmentationResult::OK);
  EXPECT_EQ(msg.header.frame_id, "base");
  EXPECT_EQ(msg.table.name, "table");
  EXPECT_NEAR(msg.table.pose.pose.position.z, -0.18, 0.002);
  ASSERT_EQ(msg.objects.size(), 2u);
  ASSERT_EQ(msg.supported_by.size(), 2u);
  // Left (+y) first: the base block at y = 0.25, then the cube.
  EXPECT_EQ(msg.objects[0].name, "obj1");
  EXPECT_NEAR(msg.objects[0].pose.pose.position.y, 0.25, 0.01);
  EXPECT_EQ(msg.objects[1].name, "obj2");
  // typed by the cell's object models, each with why
  ASSERT_EQ(msg.notes.size(), 2u);
  EXPECT_EQ(msg.objects[0].type, "base");
  EXPECT_EQ(msg.objects[1].type, "cube");
  for (std::size_t k = 0; k < msg.objects.size(); ++k) {
    EXPECT_EQ(msg.notes[k].rfind(msg.objects[k].type + ":", 0), 0u) << msg.notes[k];
  }
  for (const auto& o : msg.objects) {
    EXPECT_EQ(o.kind, iropro::Landmark::KIND_OBJECT);
    EXPECT_EQ(o.pose.header.frame_id, "base");
    EXPECT_GT(o.point_count, 100u);
    EXPECT_GT(o.color.r + o.color.g + o.color.b, 0.1f);
  }
  EXPECT_GT(msg.objects[1].color.r, msg.objects[1].color.b);  // the cube is red
  const auto markers = toMarkers(msg);
  ASSERT_EQ(markers.markers.size(), 1u + 1u + 2u * 2u);  // clear, table, box + label each
  EXPECT_EQ(markers.markers[0].action, visualization_msgs::Marker::DELETEALL);
  EXPECT_TRUE(contains(markers.markers.back().text, "obj2")) << markers.markers.back().text;
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
