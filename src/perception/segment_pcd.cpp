// segment_pcd: the tabletop pipeline on a PCD file, for offline use and the benchmark.
//   rosrun iropro segment_pcd FILE.pcd [--json] [frame option] [--params-file F] [--param k=v]...
// Prints one JSON object (with --json) or a short summary. The reported time is the pipeline's
// own (segment()); reading the file is not in it, and neither is --frame optical's levelling,
// which stands in for the TF lookup a mounted camera has (reported as "level_seconds").
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <yaml-cpp/yaml.h>
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>

#include "iropro/perception/labelled_objects.h"
#include "iropro/perception/params_file.h"
#include "iropro/perception/segmentation_image.h"
#include "iropro/perception/segmentation_json.h"
#include "iropro/perception/table_leveler.h"
#include "iropro/perception/tabletop_segmenter.h"

using namespace iropro::perception;

namespace {

const char* kUsage =
    "usage: segment_pcd FILE.pcd [options]\n"
    "  --json                     print one JSON object (default: a short summary)\n"
    "  --frame optical|zup        optical (default): a camera optical frame (z forward, y down)\n"
    "                             of unknown mount, levelled on its dominant table plane;\n"
    "                             zup: the cloud is already in a z-up frame used as base\n"
    "  --camera-pose X Y Z YAW PITCH ROLL\n"
    "                             optical-frame cloud from a camera whose camera_link has this\n"
    "                             pose in base (the work cell's Kinect: see config/workcell.yaml)\n"
    "  --transform X Y Z QX QY QZ QW\n"
    "                             the cloud frame's pose in base\n"
    "  --viewpoint X Y Z          sensor position in the cloud frame (default: the file's)\n"
    "  --params-file FILE         YAML name: value pairs (e.g. config/perception_mosd.yaml)\n"
    "  --prior FILE               objects the robot expects (YAML or JSON list of {name, type,\n"
    "                             center: [x, y, z], size: [x, y, z], yaw}, in base): a prior\n"
    "  --param NAME=VALUE         one setting (after the file); --list-params shows them all\n"
    "  --label-field NAME         per-point labels (mOSD: object = label / 10, table 1-9):\n"
    "                             adds label counts per object and the labelled objects' boxes\n"
    "  --repeat N                 run N times on fresh copies, report the median time\n"
    "  --save-image FILE.png      picture of the result (organized clouds): objects painted\n"
    "                             on the camera image, the table tinted\n";

int usageError(const std::string& message) {
  std::cerr << "segment_pcd: " << message << "\n" << kUsage;
  return 2;
}

bool parseNumbers(int argc, char** argv, int& k, int count, std::vector<double>& out) {
  out.clear();
  for (int j = 0; j < count; ++j) {
    if (k + 1 >= argc) return false;
    char* end = nullptr;
    const double v = std::strtod(argv[++k], &end);
    if (*end != '\0' || !std::isfinite(v)) return false;
    out.push_back(v);
  }
  return true;
}

bool hasField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  for (const auto& f : blob.fields)
    if (f.name == name) return true;
  return false;
}

// Camera optical frame -> camera_link (REP 103: link x forward, optical z forward).
Eigen::Matrix3f opticalToLink() {
  Eigen::Matrix3f r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // failures come back as statuses
  std::string path, frame = "optical", params_file, label_field, image_path, prior_file;
  std::vector<std::string> param_settings;
  bool json = false, have_pose = false, have_transform = false, have_viewpoint = false;
  std::vector<double> pose, transform, viewpoint;
  int repeat = 1;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--list-params") {
      const TabletopParams defaults;
      for (const auto& info : tabletopParamList()) {
        std::cout << info.name << " = ";
        switch (info.kind) {
          case ParamInfo::DOUBLE: std::cout << defaults.*info.d; break;
          case ParamInfo::INT: std::cout << defaults.*info.i; break;
          case ParamInfo::BOOL: std::cout << (defaults.*info.b ? "true" : "false"); break;
          case ParamInfo::STRING: std::cout << defaults.*info.s; break;
        }
        std::cout << "    # " << info.help << "\n";
      }
      return 0;
    } else if (a == "--json") {
      json = true;
    } else if (a == "--frame") {
      if (k + 1 >= argc) return usageError("--frame needs optical or zup");
      frame = argv[++k];
      if (frame != "optical" && frame != "zup")
        return usageError("--frame: expected optical or zup, got '" + frame + "'");
    } else if (a == "--camera-pose") {
      if (!parseNumbers(argc, argv, k, 6, pose)) return usageError("--camera-pose needs 6 numbers");
      have_pose = true;
    } else if (a == "--transform") {
      if (!parseNumbers(argc, argv, k, 7, transform)) return usageError("--transform needs 7 numbers");
      have_transform = true;
    } else if (a == "--viewpoint") {
      if (!parseNumbers(argc, argv, k, 3, viewpoint)) return usageError("--viewpoint needs 3 numbers");
      have_viewpoint = true;
    } else if (a == "--prior") {
      if (k + 1 >= argc) return usageError("--prior needs a file");
      prior_file = argv[++k];
    } else if (a == "--params-file") {
      if (k + 1 >= argc) return usageError("--params-file needs a file");
      params_file = argv[++k];
    } else if (a == "--param") {
      if (k + 1 >= argc) return usageError("--param needs NAME=VALUE");
      param_settings.push_back(argv[++k]);
    } else if (a == "--save-image") {
      if (k + 1 >= argc) return usageError("--save-image needs a file name");
      image_path = argv[++k];
    } else if (a == "--label-field") {
      if (k + 1 >= argc) return usageError("--label-field needs a field name");
      label_field = argv[++k];
    } else if (a == "--repeat") {
      std::vector<double> n;
      if (!parseNumbers(argc, argv, k, 1, n) || n[0] < 1 || n[0] > 1000)
        return usageError("--repeat needs a count from 1 to 1000");
      repeat = static_cast<int>(n[0]);
    } else if (!a.empty() && a[0] == '-') {
      return usageError("unknown option " + a);
    } else if (path.empty()) {
      path = a;
    } else {
      return usageError("one PCD file only (got " + path + " and " + a + ")");
    }
  }
  if (path.empty()) return usageError("no PCD file given");
  if (have_pose && have_transform) return usageError("--camera-pose and --transform exclude each other");

  TabletopParams params;
  std::string error;
  if (!params_file.empty() && !loadTabletopParamsFile(params_file, params, &error)) {
    std::cerr << "segment_pcd: " << error << "\n";
    return 2;
  }
  for (const auto& s : param_settings) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) return usageError("--param " + s + ": expected NAME=VALUE");
    if (!setTabletopParam(params, s.substr(0, eq), s.substr(eq + 1), &error)) return usageError("--param " + error);
  }
  if (!validateTabletopParams(params, &error)) return usageError(error);
  const TabletopSegmenter segmenter(params);

  pcl::PCLPointCloud2 blob;
  std::vector<ExpectedObject> prior;
  if (!prior_file.empty()) {
    try {
      const YAML::Node list = YAML::LoadFile(prior_file);
      for (std::size_t k = 0; k < list.size(); ++k) {
        const YAML::Node e = list[k];
        ExpectedObject o;
        o.name = e["name"] ? e["name"].as<std::string>() : "";
        o.type = e["type"].as<std::string>();
        o.box.cx = e["center"][0].as<double>();
        o.box.cy = e["center"][1].as<double>();
        o.box.cz = e["center"][2].as<double>();
        o.box.sx = e["size"][0].as<double>();
        o.box.sy = e["size"][1].as<double>();
        o.box.sz = e["size"][2].as<double>();
        o.box.yaw = e["yaw"] ? e["yaw"].as<double>() : 0.0;
        prior.push_back(o);
      }
    } catch (const std::exception& e) {
      std::cerr << "segment_pcd: " << prior_file << ": " << e.what()
                << " (expected a list of {name, type, center, size, yaw})\n";
      return 2;
    }
  }

  // PCL's reader crashes on some files that are no PCD at all (an empty file, a text file):
  // a PCD file names its FIELDS and its DATA in the header, within its first few lines.
  {
    std::ifstream in(path, std::ios::binary);
    std::string head(4096, '\0');
    in.read(&head[0], static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
    if (!in.good() && head.empty()) {
      std::cerr << "segment_pcd: " << path << ": cannot open it, or it is empty\n";
      return 2;
    }
    if (head.find("FIELDS") == std::string::npos || head.find("DATA") == std::string::npos) {
      std::cerr << "segment_pcd: " << path << ": not a PCD file (no FIELDS and DATA header)\n";
      return 2;
    }
  }
  if (pcl::io::loadPCDFile(path, blob) != 0) {
    std::cerr << "segment_pcd: " << path << ": cannot read it as a PCD file\n";
    return 2;
  }
  if (!hasField(blob, "x") || !hasField(blob, "y") || !hasField(blob, "z")) {
    std::cerr << "segment_pcd: " << path << ": no x, y, z fields\n";
    return 2;
  }
  const bool has_color = hasField(blob, "rgb") || hasField(blob, "rgba");
  Cloud original;
  pcl::fromPCLPointCloud2(blob, original);
  if (have_viewpoint) {
    original.sensor_origin_ = Eigen::Vector4f(viewpoint[0], viewpoint[1], viewpoint[2], 1.0f);
  }
  // Only the origin is used: two of the PCL test files carry a 180-degree sensor orientation
  // while their points follow the optical convention.
  original.sensor_orientation_ = Eigen::Quaternionf::Identity();
  pcl::PointCloud<pcl::Label> labels;
  if (!label_field.empty()) {
    if (!hasField(blob, label_field)) {
      std::cerr << "segment_pcd: " << path << ": no field named '" << label_field << "'\n";
      return 2;
    }
    // pcl::Label's field is "label"; a differently named one is renamed on a copy of the header.
    pcl::PCLPointCloud2 renamed = blob;
    for (auto& f : renamed.fields) {
      if (f.name == "label" && label_field != "label") f.name = "_label";
    }
    for (auto& f : renamed.fields) {
      if (f.name == label_field) f.name = "label";
    }
    pcl::fromPCLPointCloud2(renamed, labels);
  }

  // The cloud's pose in base.
  Eigen::Isometry3f to_base = Eigen::Isometry3f::Identity();
  double level_seconds = 0.0;
  Status level_status = Status::OK;
  std::string level_message;
  if (have_transform) {
    to_base.translation() = Eigen::Vector3f(transform[0], transform[1], transform[2]);
    to_base.linear() = Eigen::Quaternionf(static_cast<float>(transform[6]), transform[3], transform[4], transform[5])
                           .normalized()
                           .toRotationMatrix();
  } else if (have_pose) {
    const Eigen::Matrix3f link =
        (Eigen::AngleAxisf(pose[3], Eigen::Vector3f::UnitZ()) * Eigen::AngleAxisf(pose[4], Eigen::Vector3f::UnitY()) *
         Eigen::AngleAxisf(pose[5], Eigen::Vector3f::UnitX()))
            .toRotationMatrix();
    to_base.linear() = link * opticalToLink();
    to_base.translation() = Eigen::Vector3f(pose[0], pose[1], pose[2]);
  } else if (frame == "optical") {
    const auto t0 = std::chrono::steady_clock::now();
    TableLeveler leveler;
    leveler.setMinInliers(static_cast<std::size_t>(params.table_min_points));
    if (!leveler.estimate(original, to_base, &level_message)) level_status = Status::NO_PLANE;
    level_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  SegmentationOutput out;
  Cloud cloud;
  if (original.empty()) {
    out.status = Status::EMPTY_CLOUD;
    out.message = "the cloud has no points";
  } else if (level_status != Status::OK) {
    out.status = level_status;
    out.message = level_message;
  } else {
    std::vector<double> times, cpu_times;
    for (int r = 0; r < repeat; ++r) {
      cloud = original;  // the copy is the file reader's job, outside the timed pipeline
      out = segmenter.segment(cloud, to_base, has_color, &prior);
      times.push_back(out.seconds);
      cpu_times.push_back(out.cpu_seconds);
    }
    std::sort(times.begin(), times.end());
    std::sort(cpu_times.begin(), cpu_times.end());
    out.seconds = times[times.size() / 2];
    out.cpu_seconds = cpu_times[cpu_times.size() / 2];
  }

  std::vector<std::string> object_extras;
  std::string extra;
  if (!label_field.empty() && out.has_table) {
    // Labels of each found object's points.
    for (const auto& o : out.objects) {
      std::map<std::uint32_t, int> counts;
      for (const auto i : o.indices) ++counts[labels[i].label];
      std::ostringstream os;
      os << ", \"label_counts\": {";
      bool first = true;
      for (const auto& kv : counts) {
        os << (first ? "" : ", ") << "\"" << kv.first << "\": " << kv.second;
        first = false;
      }
      os << "}";
      object_extras.push_back(os.str());
    }
    // The labelled objects, boxed exactly as found ones are.
    const std::vector<LabelledObject> truth = labelledObjects(cloud, labels, out.table, params, has_color);
    std::ostringstream os;
    os << ", \"ground_truth\": [";
    for (std::size_t k = 0; k < truth.size(); ++k) {
      std::ostringstream ex;
      ex << ", \"id\": " << truth[k].id << ", \"labelled_points\": " << truth[k].labelled_points
         << ", \"label_values\": [";
      bool first = true;
      for (const auto v : truth[k].label_values) {
        ex << (first ? "" : ", ") << v;
        first = false;
      }
      ex << "]";
      os << (k ? ", " : "") << objectToJson(truth[k].object, ex.str());
    }
    os << "]";
    extra = os.str();
  }
  std::ostringstream lv;
  lv << ", \"level_seconds\": " << jsonNumber(level_seconds) << ", \"file\": " << jsonString(path)
     << ", \"width\": " << original.width << ", \"height\": " << original.height;
  extra = lv.str() + extra;

  if (!image_path.empty()) {
    const cv::Mat image = drawSegmentation(cloud.empty() ? original : cloud, out, has_color);
    if (image.empty()) {
      std::cerr << "segment_pcd: " << path << ": no picture: the cloud is not organized\n";
    } else if (!cv::imwrite(image_path, image)) {
      std::cerr << "segment_pcd: " << image_path << ": cannot write the picture\n";
      return 2;
    }
  }
  if (json) {
    std::cout << segmentationToJson(out, object_extras, extra) << std::endl;
  } else {
    std::printf("%s: %s: %s (%.1f ms)\n", path.c_str(), statusName(out.status), out.message.c_str(), out.seconds * 1e3);
    for (std::size_t k = 0; k < out.objects.size(); ++k) {
      const auto& o = out.objects[k];
      std::printf("  obj%zu: centre (%.3f, %.3f, %.3f) size %.3f x %.3f x %.3f yaw %.2f, %zu points\n", k + 1, o.box.cx,
                  o.box.cy, o.box.cz, o.box.sx, o.box.sy, o.box.sz, o.box.yaw, o.indices.size());
    }
  }
  return 0;
}
