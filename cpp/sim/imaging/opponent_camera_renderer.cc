#include "sim/imaging/opponent_camera_renderer.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "sim/imaging/hall_background.h"

namespace ttbot::sim {

namespace {

constexpr int kShift = 4;  // vertices in 1/16 pixel
constexpr double kScale = 1 << kShift;
constexpr int kNoiseSize = 1 << 16;

cv::Scalar ToScalar(const OpponentImageConfig::Bgr& c) { return {c[0], c[1], c[2]}; }

cv::Point Fixed(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x() * kScale)), static_cast<int>(std::lround(p.y() * kScale))};
}

// Andrew's monotone chain; hull receives the counter-clockwise hull (n ≥ 3), returns its size.
int ConvexHull(cv::Point* pts, int n, cv::Point* hull) {
  std::sort(pts, pts + n, [](const cv::Point& a, const cv::Point& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  auto cross = [](const cv::Point& o, const cv::Point& a, const cv::Point& b) {
    return static_cast<int64_t>(a.x - o.x) * (b.y - o.y) - static_cast<int64_t>(a.y - o.y) * (b.x - o.x);
  };
  int k = 0;
  for (int i = 0; i < n; ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (int i = n - 2, lower = k + 1; i >= 0; --i) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  return k - 1;
}

}  // namespace

// One moving part: a capsule (a → b), a sphere (a), or the racket blade.
struct OpponentCameraRenderer::Part {
  enum Kind { kCapsule, kSphere, kBlade } kind;
  Eigen::Vector3d a, b;
  double radius;
  cv::Scalar colour;
  const sim::RacketState* racket;
  double depth;
};

OpponentCameraRenderer::OpponentCameraRenderer(const perception::CameraModel& camera,
                                               const models::TableConfig& table, const models::RacketGeometry& racket,
                                               const OpponentImageConfig& config, uint64_t seed)
    : camera_(camera), table_(table), racket_(racket), config_(config), rng_(seed) {
  if (config.rim_points < 8 || config.rim_points > kMaxRimPoints)
    throw std::invalid_argument("rim_points: must lie in [8, 256]");
  n_rim_ = config.rim_points;
  background_ = RenderHallBackground(camera, table, config, seed ^ 0x6a09e667f3bcc909ULL);
  frame_ = background_.clone();
  noise_.resize(kNoiseSize);
  for (auto& n : noise_) n = static_cast<int8_t>(std::clamp(std::lround(rng_.Normal(0.0, config.noise_sigma)), -127L, 127L));
}

bool OpponentCameraRenderer::ProjectRim(const Eigen::Vector3d& c, const Eigen::Vector3d& u,
                                        const Eigen::Vector3d& v, cv::Point* out) const {
  for (int i = 0; i < n_rim_; ++i) {
    const double phi = 2.0 * M_PI * i / n_rim_;
    Eigen::Vector2d px;
    if (!camera_.Project(c + racket_.radius * (std::cos(phi) * u + std::sin(phi) * v), &px)) return false;
    out[i] = Fixed(px);
  }
  return true;
}

void OpponentCameraRenderer::Grow(const cv::Point* pts, int n) {
  for (int i = 0; i < n; ++i) {
    const int x = pts[i].x >> kShift, y = pts[i].y >> kShift;
    box_ |= cv::Rect(x - 2, y - 2, 5, 5);  // anti-aliased border
  }
}

void OpponentCameraRenderer::DrawPart(const Part& p) {
  const double f = camera_.fy;
  auto depth_of = [&](const Eigen::Vector3d& x) { return (camera_.R * x + camera_.t).z(); };
  if (p.kind == Part::kCapsule || p.kind == Part::kSphere) {
    Eigen::Vector2d pa, pb;
    if (!camera_.Project(p.a, &pa)) return;
    const Eigen::Vector3d b = p.kind == Part::kCapsule ? p.b : p.a;
    if (!camera_.Project(b, &pb)) return;
    const double r_px = f * p.radius / std::max(1e-3, 0.5 * (depth_of(p.a) + depth_of(b)));
    // cv::circle and thick cv::line allocate (OpenCV's ellipse code uses a std::vector), so the
    // capsule's outline (two half circles) is filled as one convex polygon from a fixed array.
    constexpr int kHalf = 12;
    std::array<cv::Point, 2 * kHalf> outline;
    const Eigen::Vector2d axis = (pb - pa).norm() > 1e-9 ? Eigen::Vector2d((pb - pa).normalized()) : Eigen::Vector2d(1, 0);
    const double base = std::atan2(axis.y(), axis.x());
    for (int k = 0; k < kHalf; ++k) {
      const double a = base + M_PI / 2 + M_PI * k / (kHalf - 1);  // around pa, away from pb
      outline[k] = Fixed(pa + r_px * Eigen::Vector2d(std::cos(a), std::sin(a)));
      outline[kHalf + k] = Fixed(pb + r_px * Eigen::Vector2d(std::cos(a + M_PI), std::sin(a + M_PI)));
    }
    cv::fillConvexPoly(frame_, outline.data(), 2 * kHalf, p.colour, cv::LINE_AA, kShift);
    const int r = static_cast<int>(std::ceil(r_px)) + 2;
    box_ |= cv::Rect(cv::Point(int(std::min(pa.x(), pb.x())) - r, int(std::min(pa.y(), pb.y())) - r),
                     cv::Point(int(std::max(pa.x(), pb.x())) + r + 1, int(std::max(pa.y(), pb.y())) + r + 1));
    return;
  }
  // The blade.
  const sim::RacketState& rs = *p.racket;
  const Eigen::Matrix3d Rb = rs.orientation.toRotationMatrix();
  const Eigen::Vector3d n = rs.normal.normalized();
  Eigen::Vector3d u = Rb.col(0) - Rb.col(0).dot(n) * n;
  if (u.norm() < 1e-9) u = n.unitOrthogonal();
  u.normalize();
  const Eigen::Vector3d v = n.cross(u);
  const double h = racket_.half_thickness;
  if (!ProjectRim(rs.center + h * n, u, v, front_.data()) || !ProjectRim(rs.center - h * n, u, v, back_.data())) {
    face_ok_ = false;
    return;
  }
  std::copy(front_.begin(), front_.begin() + n_rim_, hull_in_.begin());
  std::copy(back_.begin(), back_.begin() + n_rim_, hull_in_.begin() + n_rim_);
  const int nh = ConvexHull(hull_in_.data(), 2 * n_rim_, hull_.data());
  cv::fillConvexPoly(frame_, hull_.data(), nh, ToScalar(config_.blade_edge), cv::LINE_AA, kShift);
  face_red_ = (camera_.Center() - rs.center).dot(n) > 0;
  const cv::Point* face = face_red_ ? front_.data() : back_.data();
  cv::fillConvexPoly(frame_, face, n_rim_, ToScalar(face_red_ ? config_.red_rubber : config_.black_rubber),
                     cv::LINE_AA, kShift);
  face_ok_ = true;
  Grow(hull_.data(), nh);
}

void OpponentCameraRenderer::AddNoise(const cv::Rect& r) {
  if (config_.noise_sigma <= 0) return;
  for (int y = r.y; y < r.y + r.height; ++y) {
    uint8_t* row = frame_.ptr<uint8_t>(y) + 3 * r.x;
    int k = static_cast<int>(rng_.NextU64() & (kNoiseSize - 1));
    for (int i = 0; i < 3 * r.width; ++i, k = (k + 1) & (kNoiseSize - 1))
      row[i] = cv::saturate_cast<uint8_t>(row[i] + noise_[k]);
  }
}

bool OpponentCameraRenderer::Render(double t, const sim::RacketState& racket, const OpponentFigure& fig,
                                    const Eigen::Vector3d* ball_pos, const cv::Mat** image) {
  *image = &frame_;
  if (t >= config_.dead_after_s) return false;
  if (rng_.Uniform01() < config_.drop_probability) return false;

  const cv::Rect full(0, 0, frame_.cols, frame_.rows);
  dirty_ &= full;
  if (dirty_.area() > 0) background_(dirty_).copyTo(frame_(dirty_));
  box_ = cv::Rect();

  const cv::Scalar skin = ToScalar(config_.skin), shirt = ToScalar(config_.shirt);
  std::array<Part, 9> parts = {{
      {Part::kCapsule, fig.hip, fig.neck, fig.torso_radius, shirt, nullptr, 0},
      {Part::kSphere, fig.head, fig.head, fig.head_radius, skin, nullptr, 0},
      {Part::kCapsule, fig.shoulder, fig.elbow, fig.arm_radius, shirt, nullptr, 0},
      {Part::kCapsule, fig.elbow, fig.hand, 0.8 * fig.arm_radius, skin, nullptr, 0},
      {Part::kSphere, fig.hand, fig.hand, fig.arm_radius, skin, nullptr, 0},
      {Part::kCapsule, fig.handle_root, fig.hand, 0.014, ToScalar(config_.handle), nullptr, 0},
      {Part::kBlade, racket.center, racket.center, racket_.radius, {}, &racket, 0},
      {Part::kSphere, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.02, ToScalar(config_.ball), nullptr, 0},
      {Part::kSphere, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0, {}, nullptr, 0},
  }};
  int n_parts = 7;
  if (ball_pos) parts[n_parts++].a = *ball_pos, parts[n_parts - 1].b = *ball_pos;
  for (int i = 0; i < n_parts; ++i) parts[i].depth = (camera_.R * (0.5 * (parts[i].a + parts[i].b)) + camera_.t).z();
  std::sort(parts.begin(), parts.begin() + n_parts, [](const Part& a, const Part& b) { return a.depth > b.depth; });
  face_ok_ = false;
  for (int i = 0; i < n_parts; ++i) DrawPart(parts[i]);

  box_ &= full;
  AddNoise(box_);
  dirty_ = box_;
  return true;
}

void OpponentCameraRenderer::VisibleFaceMask(cv::Mat* mask) const {
  *mask = cv::Mat::zeros(frame_.rows, frame_.cols, CV_8U);
  if (!face_ok_) return;
  cv::fillConvexPoly(*mask, face_red_ ? front_.data() : back_.data(), n_rim_, cv::Scalar(255), cv::LINE_8, kShift);
}

}  // namespace ttbot::sim
