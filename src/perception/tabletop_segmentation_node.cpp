// tabletop_segmentation: the ROS shell around TabletopSegmenter.
//   sub  ~cloud    sensor_msgs/PointCloud2 (remapped to the camera's registered points)
//   srv  ~segment  iropro/Segment: waits up to a timeout for a cloud, returns the result
//   pub  ~result   iropro/SegmentationResult (latched), ~markers visualization_msgs/MarkerArray
// Every pipeline setting is a ~param of the same name (see tabletopParamList()); the node's own
// are target_frame, tf_timeout, wait_timeout, fresh_cloud, continuous, continuous_period.
#include <condition_variable>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <string>

#include <pcl/console/print.h>
#include <pcl_conversions/pcl_conversions.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>
#include <Eigen/Geometry>

#include <iropro/Segment.h>
#include <iropro/SegmentationResult.h>

#include "iropro/perception/ros_conversion.h"
#include "iropro/perception/tabletop_segmenter.h"

namespace iropro {
namespace perception {

namespace {

// Reads every pipeline setting from private params, keeping the struct's default when unset.
// A param that is set but of the wrong type is an error, not silently the default.
bool readParams(const ros::NodeHandle& pnh, TabletopParams& params, std::string* error) {
  for (const auto& info : tabletopParamList()) {
    if (!pnh.hasParam(info.name)) continue;
    bool ok = false;
    const char* expected = "";
    switch (info.kind) {
      case ParamInfo::DOUBLE:
        ok = pnh.getParam(info.name, params.*info.d);
        expected = "a number";
        break;
      case ParamInfo::INT:
        ok = pnh.getParam(info.name, params.*info.i);
        expected = "an integer";
        break;
      case ParamInfo::BOOL:
        ok = pnh.getParam(info.name, params.*info.b);
        expected = "true or false";
        break;
      case ParamInfo::STRING:
        ok = pnh.getParam(info.name, params.*info.s);
        expected = "a string";
        break;
    }
    if (!ok) {
      *error = pnh.resolveName(info.name) + ": expected " + expected;
      return false;
    }
  }
  return validateTabletopParams(params, error);
}

// A cloud's layout must hold its own data, and x, y, z must be float32 fields inside a point;
// anything else would be read out of bounds by the conversion.
bool checkLayout(const sensor_msgs::PointCloud2& msg, std::string* why) {
  if (msg.point_step == 0 || msg.row_step < static_cast<std::uint64_t>(msg.width) * msg.point_step ||
      msg.data.size() < static_cast<std::uint64_t>(msg.row_step) * msg.height) {
    *why = "malformed cloud: " + std::to_string(msg.data.size()) + " bytes of data for " + std::to_string(msg.width) +
           " x " + std::to_string(msg.height) + " points of " + std::to_string(msg.point_step) + " bytes (row_step " +
           std::to_string(msg.row_step) + ")";
    return false;
  }
  for (const char* name : {"x", "y", "z"}) {
    bool found = false;
    for (const auto& f : msg.fields) {
      if (f.name != name) continue;
      found = f.datatype == sensor_msgs::PointField::FLOAT32 && f.offset + 4 <= msg.point_step;
    }
    if (!found) {
      *why = std::string("the cloud has no float32 field '") + name + "'";
      return false;
    }
  }
  return true;
}

bool hasColor(const sensor_msgs::PointCloud2& msg) {
  for (const auto& f : msg.fields)
    if (f.name == "rgb" || f.name == "rgba") return true;
  return false;
}

}  // namespace

class TabletopSegmentationNode {
 public:
  TabletopSegmentationNode() : pnh_("~"), listener_(tf_buffer_) {}

  bool start() {
    TabletopParams params;
    std::string error;
    if (!readParams(pnh_, params, &error)) {
      ROS_FATAL("tabletop_segmentation: bad parameter: %s", error.c_str());
      return false;
    }
    segmenter_.setParams(params);
    pnh_.param<std::string>("target_frame", target_frame_, "base");
    pnh_.param("tf_timeout", tf_timeout_, 0.5);
    pnh_.param("wait_timeout", wait_timeout_, 3.0);
    pnh_.param("fresh_cloud", fresh_cloud_, true);
    pnh_.param("continuous", continuous_, false);
    pnh_.param("continuous_period", continuous_period_, 0.5);
    if (tf_timeout_ < 0 || wait_timeout_ <= 0 || continuous_period_ < 0) {
      ROS_FATAL(
          "tabletop_segmentation: tf_timeout must be >= 0, wait_timeout > 0 and "
          "continuous_period >= 0 (got %.3f, %.3f, %.3f)",
          tf_timeout_, wait_timeout_, continuous_period_);
      return false;
    }
    result_pub_ = pnh_.advertise<SegmentationResult>("result", 1, /*latch=*/true);
    markers_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>("markers", 1, /*latch=*/true);
    cloud_sub_ = pnh_.subscribe("cloud", 1, &TabletopSegmentationNode::onCloud, this);
    service_ = pnh_.advertiseService("segment", &TabletopSegmentationNode::onSegment, this);
    ROS_INFO(
        "tabletop_segmentation: listening on %s, results in %s (%s clustering, table >= %d "
        "points, objects %d-%d points)",
        cloud_sub_.getTopic().c_str(), target_frame_.c_str(), params.clustering.c_str(), params.table_min_points,
        params.cluster_min_points, params.cluster_max_points);
    return true;
  }

 private:
  void onCloud(const sensor_msgs::PointCloud2ConstPtr& msg) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      latest_ = msg;
      ++received_;
    }
    arrived_.notify_all();
    if (continuous_ && (ros::WallTime::now() - last_continuous_).toSec() >= continuous_period_) {
      last_continuous_ = ros::WallTime::now();
      publish(process(*msg));
    }
  }

  bool onSegment(Segment::Request& req, Segment::Response& res) {
    const double timeout = req.timeout > 0 ? req.timeout : wait_timeout_;
    sensor_msgs::PointCloud2ConstPtr cloud;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      const std::uint64_t seen = received_;
      // A fresh cloud is one that arrives after the request: the scene may have just changed.
      auto ready = [&] { return latest_ && (!fresh_cloud_ || received_ > seen); };
      const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
      while (!ready() && ros::ok() && ros::WallTime::now() < deadline) {
        arrived_.wait_for(lock, std::chrono::milliseconds(50));
      }
      if (ready()) cloud = latest_;
    }
    if (!cloud) {
      res.result.header.frame_id = target_frame_;
      res.result.header.stamp = ros::Time::now();
      res.result.status = SegmentationResult::NO_CLOUD;
      res.result.message = "no " + std::string(fresh_cloud_ ? "new " : "") + "cloud on " + cloud_sub_.getTopic() +
                           " within " + std::to_string(timeout) + " s";
      res.result.table.pose.pose.orientation.w = 1.0;
      ROS_WARN("tabletop_segmentation: %s", res.result.message.c_str());
      publish(res.result);
      return true;
    }
    std::vector<ExpectedObject> prior;
    std::string why;
    if (!expectedObjects(req.expected, &prior, &why)) {
      ROS_WARN("tabletop_segmentation: the expected objects are not used: %s", why.c_str());
      prior.clear();
    }
    res.result = process(*cloud, &prior);
    publish(res.result);
    return true;
  }

  // The request's expected objects (the robot's world model) in the target frame.
  bool expectedObjects(const std::vector<Landmark>& in, std::vector<ExpectedObject>* out, std::string* why) {
    for (const auto& lm : in) {
      if (lm.kind != Landmark::KIND_OBJECT) continue;
      Eigen::Isometry3d to_target = Eigen::Isometry3d::Identity();
      const std::string& frame = lm.pose.header.frame_id;
      if (!frame.empty() && frame != target_frame_) {
        try {
          to_target = tf2::transformToEigen(
              tf_buffer_.lookupTransform(target_frame_, frame, ros::Time(0), ros::Duration(tf_timeout_)));
        } catch (const tf2::TransformException& e) {
          *why = "cannot transform expected object '" + lm.name + "' from '" + frame + "': " + e.what();
          return false;
        }
      }
      const auto& q = lm.pose.pose.orientation;
      const Eigen::Quaterniond rot(q.w, q.x, q.y, q.z);
      if (!(rot.norm() > 1e-6)) {
        *why = "expected object '" + lm.name + "' has no orientation";
        return false;
      }
      const Eigen::Vector3d c =
          to_target * Eigen::Vector3d(lm.pose.pose.position.x, lm.pose.pose.position.y, lm.pose.pose.position.z);
      const Eigen::Vector3d x = to_target.linear() * (rot.normalized() * Eigen::Vector3d::UnitX());
      ExpectedObject e;
      e.name = lm.name;
      e.type = lm.type;
      e.box.cx = c.x();
      e.box.cy = c.y();
      e.box.cz = c.z();
      e.box.sx = lm.size.x;
      e.box.sy = lm.size.y;
      e.box.sz = lm.size.z;
      e.box.yaw = std::atan2(x.y(), x.x());
      out->push_back(e);
    }
    return true;
  }

  SegmentationResult process(const sensor_msgs::PointCloud2& msg, const std::vector<ExpectedObject>* prior = nullptr) {
    std::lock_guard<std::mutex> lock(process_mutex_);
    SegmentationOutput out;
    auto fail = [&](Status status, const std::string& why) {
      out.status = status;
      out.message = why;
      SegmentationResult r = toMessage(out, target_frame_, msg.header.stamp);
      ROS_WARN("tabletop_segmentation: %s: %s", statusName(status), why.c_str());
      return r;
    };
    if (msg.width == 0 || msg.height == 0) return fail(Status::EMPTY_CLOUD, "the cloud has no points");
    std::string why;
    if (!checkLayout(msg, &why)) return fail(Status::NO_VALID_POINTS, why);
    if (msg.header.frame_id.empty()) return fail(Status::TF_ERROR, "the cloud has no frame_id");

    Eigen::Isometry3f to_target = Eigen::Isometry3f::Identity();
    if (msg.header.frame_id != target_frame_) {
      try {
        const auto tf = tf_buffer_.lookupTransform(target_frame_, msg.header.frame_id, msg.header.stamp,
                                                   ros::Duration(tf_timeout_));
        to_target = tf2::transformToEigen(tf).cast<float>();
      } catch (const tf2::TransformException& e) {
        return fail(Status::TF_ERROR, "cannot transform the cloud from '" + msg.header.frame_id + "' to '" +
                                          target_frame_ + "': " + e.what());
      }
    }
    // The one copy of the frame: the message is shared with other subscribers.
    Cloud cloud;
    pcl::fromROSMsg(msg, cloud);
    cloud.sensor_origin_ = Eigen::Vector4f(0, 0, 0, 1);  // the cloud frame is the sensor's
    out = segmenter_.segment(cloud, to_target, hasColor(msg), prior);
    SegmentationResult result = toMessage(out, target_frame_, msg.header.stamp);
    if (out.status == Status::OK || out.status == Status::NO_OBJECTS) {
      ROS_INFO("tabletop_segmentation: %s (%.1f ms)", out.message.c_str(), out.seconds * 1e3);
    } else {
      ROS_WARN("tabletop_segmentation: %s: %s", statusName(out.status), out.message.c_str());
    }
    return result;
  }

  void publish(const SegmentationResult& result) {
    result_pub_.publish(result);
    markers_pub_.publish(toMarkers(result));
  }

  ros::NodeHandle nh_, pnh_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener listener_;
  TabletopSegmenter segmenter_;
  std::string target_frame_;
  double tf_timeout_ = 0.5, wait_timeout_ = 3.0, continuous_period_ = 0.5;
  bool fresh_cloud_ = true, continuous_ = false;
  ros::WallTime last_continuous_;
  ros::Subscriber cloud_sub_;
  ros::ServiceServer service_;
  ros::Publisher result_pub_, markers_pub_;
  std::mutex mutex_, process_mutex_;
  std::condition_variable arrived_;
  sensor_msgs::PointCloud2ConstPtr latest_;
  std::uint64_t received_ = 0;
};

}  // namespace perception
}  // namespace iropro

int main(int argc, char** argv) {
  ros::init(argc, argv, "tabletop_segmentation");
  // PCL reports what the pipeline handles itself (no plane, missing colour fields) on every frame.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  iropro::perception::TabletopSegmentationNode node;
  if (!node.start()) return 1;
  // Two threads: a service call waiting for a cloud must not block the cloud callback.
  ros::AsyncSpinner spinner(2);
  spinner.start();
  ros::waitForShutdown();
  return 0;
}
