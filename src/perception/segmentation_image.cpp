#include "iropro/perception/segmentation_image.h"

#include <string>

#include <opencv2/imgproc.hpp>

namespace iropro {
namespace perception {

namespace {

cv::Vec3b paletteColor(std::size_t k) {
  static const cv::Vec3b colors[] = {{60, 60, 230},   {60, 200, 60},   {230, 120, 40}, {40, 200, 230},
                                     {200, 60, 200},  {230, 230, 60},  {120, 60, 160}, {60, 140, 240},
                                     {160, 220, 120}, {240, 160, 160}, {90, 160, 90},  {200, 200, 200}};
  return colors[k % (sizeof(colors) / sizeof(colors[0]))];
}

}  // namespace

cv::Mat drawSegmentation(const Cloud& cloud, const SegmentationOutput& out, bool has_color) {
  if (!cloud.isOrganized()) return cv::Mat();
  const int w = static_cast<int>(cloud.width), h = static_cast<int>(cloud.height);
  cv::Mat image(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const auto& p = cloud(u, v);
      cv::Vec3b& px = image.at<cv::Vec3b>(v, u);
      if (!std::isfinite(p.z)) {
        px = cv::Vec3b(40, 0, 40);
      } else if (has_color) {
        px = cv::Vec3b(p.b / 2, p.g / 2, p.r / 2);
      } else {
        px = cv::Vec3b(90, 90, 90);
      }
    }
  }
  for (const auto i : out.table_indices) {
    cv::Vec3b& px = image.at<cv::Vec3b>(static_cast<int>(i) / w, static_cast<int>(i) % w);
    px = cv::Vec3b(px[0] / 2 + 100, px[1] / 2 + 40, px[2] / 2);
  }
  for (std::size_t k = 0; k < out.objects.size(); ++k) {
    const cv::Vec3b c = paletteColor(k);
    cv::Mat mask(h, w, CV_8UC1, cv::Scalar(0));
    for (const auto i : out.objects[k].indices) {
      const int v = static_cast<int>(i) / w, u = static_cast<int>(i) % w;
      image.at<cv::Vec3b>(v, u) = c;
      mask.at<std::uint8_t>(v, u) = 255;
    }
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(image, contours, -1, cv::Scalar(255, 255, 255), 1);
    const cv::Moments m = cv::moments(mask, true);
    if (m.m00 > 0) {
      const cv::Point at(static_cast<int>(m.m10 / m.m00) - 8, static_cast<int>(m.m01 / m.m00) + 6);
      const std::string label = std::to_string(k + 1);
      cv::putText(image, label, at, cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 0), 3);
      cv::putText(image, label, at, cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(255, 255, 255), 1);
    }
  }
  const std::string status = statusName(out.status);
  cv::putText(image, status + ": " + std::to_string(out.objects.size()) + " objects", cv::Point(8, 22),
              cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1);
  return image;
}

}  // namespace perception
}  // namespace iropro
