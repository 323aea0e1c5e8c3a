#include "iropro/perception/horizontal_plane_finder.h"

#include <cmath>
#include <sstream>

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/common/centroid.h>
#include <pcl/common/eigen.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

namespace iropro {
namespace perception {

namespace {

// Least-squares plane through `indices` (smallest eigenvector of their covariance).
bool fitPlane(const Cloud& cloud, const pcl::Indices& indices, const Eigen::Vector3f& up, Eigen::Vector3f& normal,
              float& offset) {
  if (indices.size() < 3) return false;
  EIGEN_ALIGN16 Eigen::Matrix3f cov;
  Eigen::Vector4f centroid;
  if (pcl::computeMeanAndCovarianceMatrix(cloud, indices, cov, centroid) < 3) return false;
  float eigenvalue;
  Eigen::Vector3f eigenvector;
  pcl::eigen33(cov, eigenvalue, eigenvector);
  if (!eigenvector.allFinite()) return false;
  normal = eigenvector.normalized();
  if (normal.dot(up) < 0) normal = -normal;
  offset = -normal.dot(centroid.head<3>());
  return true;
}

pcl::Indices within(const Cloud& cloud, const pcl::Indices& candidates, const Eigen::Vector3f& n, float offset,
                    float band) {
  pcl::Indices out;
  out.reserve(candidates.size());
  for (const auto i : candidates) {
    const auto& p = cloud[i];
    if (std::fabs(n.x() * p.x + n.y() * p.y + n.z() * p.z + offset) <= band) out.push_back(i);
  }
  return out;
}

}  // namespace

bool HorizontalPlaneFinder::find(const Cloud& cloud, const pcl::Indices& candidates, PlaneFit& plane,
                                 std::string* why) const {
  auto fail = [&](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  if (candidates.size() < min_inliers_ || candidates.size() < 3) {
    std::ostringstream os;
    os << "only " << candidates.size() << " points to search for a plane in, fewer than the " << min_inliers_
       << " a table needs";
    return fail(os.str());
  }

  // The subsample RANSAC sees: a regular grid of an organized cloud keeps the plane's shape.
  pcl::IndicesPtr sample(new pcl::Indices);
  if (cloud.isOrganized() && stride_ > 1) {
    const auto width = static_cast<pcl::index_t>(cloud.width);
    for (const auto i : candidates)
      if ((i % width) % stride_ == 0 && (i / width) % stride_ == 0) sample->push_back(i);
  } else {
    const std::size_t step = static_cast<std::size_t>(stride_) * stride_;
    for (std::size_t k = 0; k < candidates.size(); k += step) sample->push_back(candidates[k]);
  }
  if (sample->size() < 3) return fail("too few points left after subsampling to fit a plane");

  // RANSAC only ever reads the cloud; the aliasing pointer avoids a copy of it.
  Cloud::ConstPtr input(&cloud, [](const Cloud*) {});
  pcl::SACSegmentation<PointT> sac;
  sac.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setAxis(up_);
  sac.setEpsAngle(max_angle_);
  sac.setDistanceThreshold(inlier_distance_);
  sac.setMaxIterations(max_iterations_);
  sac.setOptimizeCoefficients(false);
  sac.setInputCloud(input);
  sac.setIndices(sample);
  pcl::PointIndices sample_inliers;
  pcl::ModelCoefficients coefficients;
  sac.segment(sample_inliers, coefficients);
  if (coefficients.values.size() != 4 || sample_inliers.indices.size() < 3) {
    std::ostringstream os;
    os << "no plane within " << max_angle_ * 180.0 / M_PI << " deg of horizontal among " << candidates.size()
       << " points";
    return fail(os.str());
  }

  Eigen::Vector3f n(coefficients.values[0], coefficients.values[1], coefficients.values[2]);
  float offset = coefficients.values[3];
  const float len = n.norm();
  n /= len;
  offset /= len;
  if (n.dot(up_) < 0) {
    n = -n;
    offset = -offset;
  }

  // Refit by least squares, first in the RANSAC band, then in the tighter one. A quarter of
  // the points (every other row and column) pins the plane down as well as all of them; the
  // reported inliers are then taken from every point.
  pcl::Indices refit_sample;
  if (cloud.isOrganized()) {
    const auto width = static_cast<pcl::index_t>(cloud.width);
    refit_sample.reserve(candidates.size() / 4 + 1);
    for (const auto i : candidates)
      if (((i % width) & 1) == 0 && ((i / width) & 1) == 0) refit_sample.push_back(i);
  } else {
    for (std::size_t k = 0; k < candidates.size(); k += 4) refit_sample.push_back(candidates[k]);
  }
  if (refit_sample.size() < 3) refit_sample = candidates;
  float band = inlier_distance_;
  for (int pass = 0; pass < 2; ++pass) {
    const pcl::Indices near = within(cloud, refit_sample, n, offset, band);
    Eigen::Vector3f refined;
    float refined_offset;
    if (!fitPlane(cloud, near, up_, refined, refined_offset)) break;
    n = refined;
    offset = refined_offset;
    band = refine_distance_;
  }
  pcl::Indices inliers = within(cloud, candidates, n, offset, refine_distance_);
  const float angle = std::acos(std::min(1.0f, std::fabs(n.dot(up_))));
  if (angle > max_angle_) {
    std::ostringstream os;
    os << "the largest plane is tilted " << angle * 180.0 / M_PI << " deg, more than the " << max_angle_ * 180.0 / M_PI
       << " deg allowed";
    return fail(os.str());
  }
  if (inliers.size() < min_inliers_) {
    std::ostringstream os;
    os << "the largest horizontal plane has " << inliers.size() << " points, fewer than the " << min_inliers_
       << " a table needs";
    return fail(os.str());
  }
  plane.normal = n;
  plane.offset = offset;
  plane.inliers = std::move(inliers);
  return true;
}

}  // namespace perception
}  // namespace iropro
