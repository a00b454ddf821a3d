#include "sim/imaging/racket_disc_mask.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace ttbot::sim {

bool RenderRacketDiscMask(const perception::CameraModel& camera, const Eigen::Vector3d& center,
                          const Eigen::Vector3d& normal, const RacketDiscMaskOptions& o, common::Rng* rng,
                          cv::Mat* mask, cv::Rect* window) {
  const Eigen::Vector3d n = normal.normalized(), u = n.unitOrthogonal(), v = n.cross(u);
  std::vector<cv::Point2f> rim;
  for (const double side : {-1.0, 1.0}) {
    if (o.half_thickness == 0.0 && side > 0) break;
    for (int k = 0; k < o.rim_vertices; ++k) {
      const double a = 2 * M_PI * k / o.rim_vertices;
      const Eigen::Vector3d p = center + side * o.half_thickness * n + o.radius * (std::cos(a) * u + std::sin(a) * v);
      Eigen::Vector2d px;
      if (!camera.Project(p, &px)) return false;
      rim.emplace_back(static_cast<float>(px.x() + o.vertex_noise_px * rng->Normal()),
                       static_cast<float>(px.y() + o.vertex_noise_px * rng->Normal()));
    }
  }
  std::vector<cv::Point2f> hull;
  cv::convexHull(rim, hull);
  cv::Rect2f box = cv::boundingRect(hull);
  cv::Rect w(static_cast<int>(std::floor(box.x)) - o.window_margin_px, static_cast<int>(std::floor(box.y)) - o.window_margin_px,
             static_cast<int>(std::ceil(box.width)) + 2 * o.window_margin_px + 1,
             static_cast<int>(std::ceil(box.height)) + 2 * o.window_margin_px + 1);
  w &= cv::Rect(0, 0, camera.width, camera.height);
  if (w.width < 2 || w.height < 2) return false;
  // A pixel is racket when its centre (integer coordinates in OpenCV) lies inside the silhouette:
  // an unbiased sampling of the outline (cv::fillConvexPoly also paints the pixels its edges touch,
  // which grows the shape by about half a pixel).
  cv::Mat m = cv::Mat::zeros(w.size(), CV_8U);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      if (cv::pointPolygonTest(hull, cv::Point2f(static_cast<float>(x + w.x), static_cast<float>(y + w.y)), false) > 0)
        m.at<uint8_t>(y, x) = 255;
  if (o.boundary_flip > 0) {
    cv::Mat eroded, dilated;
    cv::erode(m, eroded, cv::Mat());
    cv::dilate(m, dilated, cv::Mat());
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x)
        if (eroded.at<uint8_t>(y, x) != dilated.at<uint8_t>(y, x) && rng->Uniform01() < o.boundary_flip)
          m.at<uint8_t>(y, x) = m.at<uint8_t>(y, x) ? 0 : 255;
  }
  for (int k = 0; k < o.false_pixels; ++k)
    m.at<uint8_t>(static_cast<int>(rng->Uniform01() * m.rows), static_cast<int>(rng->Uniform01() * m.cols)) = 255;
  *mask = m;
  *window = w;
  return true;
}

}  // namespace ttbot::sim
