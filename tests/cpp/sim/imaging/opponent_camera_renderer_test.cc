// The opponent-camera renderer (imaging/opponent_camera_renderer.h): the blade's visible face is
// the true projected ellipse (area and centroid against the analytic projection of the rim
// circle), red on the normal's side and black on the other, the frame is redrawn only where
// the scene changed, with one small allocation per filled polygon (OpenCV's) and no other.
#include "sim/imaging/opponent_camera_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "sim/world/world_config.h"
#include "support/allocation_counter.h"

namespace ttbot::sim {
namespace {

struct Scene {
  sim::WorldConfig wc;
  perception::CameraModel cam = perception::CameraModel::FromConfig(wc.cameras.opponent_cameras[0]);
  OpponentImageConfig ic;
  Scene() { ic.drop_probability = 0; }
};

sim::RacketState Racket(const Eigen::Vector3d& normal) {
  sim::RacketState r;
  r.center = {1.7, 0.2, 1.1};
  r.normal = normal.normalized();
  r.orientation = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), r.normal);
  return r;
}

TEST(OpponentCameraRenderer, FaceIsTheProjectedEllipseInTheRightColour) {
  Scene s;
  OpponentCameraRenderer renderer(s.cam, s.wc.table, s.wc.racket, s.ic, 1);
  for (const Eigen::Vector3d n : {Eigen::Vector3d(-1, 0.3, 0.2), Eigen::Vector3d(1, -0.2, 0.4)}) {
    const sim::RacketState r = Racket(n);
    const cv::Mat* img = nullptr;
    ASSERT_TRUE(renderer.Render(0.0, r, PoseOpponentFigure(r, s.wc.racket), nullptr, &img));
    cv::Mat mask;
    renderer.VisibleFaceMask(&mask);
    // Analytic: the polygon of many projected rim points of the visible face's circle.
    const bool red = (s.cam.Center() - r.center).dot(r.normal) > 0;
    EXPECT_EQ(renderer.last_face_red(), red);
    const Eigen::Vector3d c = r.center + (red ? 1 : -1) * s.wc.racket.half_thickness * r.normal;
    const Eigen::Vector3d u = r.normal.unitOrthogonal(), v = r.normal.cross(u);
    double area = 0, perimeter = 0;
    Eigen::Vector2d prev, first, centroid = Eigen::Vector2d::Zero();
    const int N = 2000;
    for (int i = 0; i <= N; ++i) {
      Eigen::Vector2d p;
      ASSERT_TRUE(s.cam.Project(c + s.wc.racket.radius * (std::cos(2 * M_PI * i / N) * u + std::sin(2 * M_PI * i / N) * v), &p));
      if (i > 0) {
        const double cr = prev.x() * p.y() - p.x() * prev.y();
        area += 0.5 * cr;
        perimeter += (p - prev).norm();
        centroid += (prev + p) * cr / 6.0;
      }
      prev = p;
    }
    centroid /= area;
    area = std::abs(area);
    const cv::Moments m = cv::moments(mask, true);
    std::printf("face %s: %.1f px (analytic %.1f), centroid off by %.3f px\n", red ? "red" : "black", m.m00, area,
                (Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00) - centroid).norm());
    // The truth mask is filled without anti-aliasing and keeps its boundary pixels: about half a
    // pixel of extra width along the outline.
    EXPECT_NEAR(m.m00, area + 0.5 * perimeter, 0.15 * perimeter);
    EXPECT_LT((Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00) - centroid).norm(), 0.3);
    // The image's colour at the face's centroid is the rubber's (noise aside).
    const cv::Vec3b px = img->at<cv::Vec3b>(int(std::lround(centroid.y())), int(std::lround(centroid.x())));
    const auto& want = red ? s.ic.red_rubber : s.ic.black_rubber;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(px[k], want[k], 15);
  }
}

TEST(OpponentCameraRenderer, RedrawsOnlyTheChangedRegion) {
  Scene s;
  s.ic.noise_sigma = 0;
  OpponentCameraRenderer renderer(s.cam, s.wc.table, s.wc.racket, s.ic, 2);
  const cv::Mat* img = nullptr;
  sim::RacketState r = Racket({-1, 0, 0.3});
  renderer.Render(0.0, r, PoseOpponentFigure(r, s.wc.racket), nullptr, &img);
  const long before = ttbot::test_support::Allocations();
  for (int k = 0; k < 50; ++k) {
    r.center.y() = 0.2 + 0.01 * k;
    const Eigen::Vector3d ball(1.0, 0.1 * k / 50.0, 1.0);
    renderer.Render(0.01 * k, r, PoseOpponentFigure(r, s.wc.racket), &ball, &img);
  }
  // Not yet zero: OpenCV 4.6's cv::fillConvexPoly copies the vertices into a std::vector of
  // 64-bit points, one small allocation per filled polygon (9 per frame here). Replacing it with
  // an own scan-line filler is the open item; this bounds the count meanwhile.
  EXPECT_LE(ttbot::test_support::Allocations() - before, 50 * 9);
  // Far from the figure the frame is exactly the background; near the racket it is not.
  cv::Mat diff;
  cv::absdiff(*img, renderer.background(), diff);
  EXPECT_EQ(cv::countNonZero(diff.reshape(1)(cv::Rect(0, 0, 3 * 640, 100))), 0);
  Eigen::Vector2d p;
  ASSERT_TRUE(s.cam.Project(r.center, &p));
  EXPECT_GT(cv::countNonZero(diff.reshape(1)(cv::Rect(3 * (int(p.x()) - 5), int(p.y()) - 5, 30, 10))), 10);
}

}  // namespace
}  // namespace ttbot::sim
