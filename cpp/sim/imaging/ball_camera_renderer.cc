#include "sim/imaging/ball_camera_renderer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "sim/imaging/static_scene.h"

namespace ttbot::sim {
namespace {

constexpr int kMaxCapsules = 12;
constexpr int kMaxPolygons = 2;
constexpr int kBladeVertices = 24;
constexpr int kLogoVertices = 12;
static_assert(kMaxCapsules + kMaxPolygons <= BallCameraRenderer::kMaxDirty, "one rectangle per figure part");

struct CapsuleItem {
  Eigen::Vector2d a, b;
  double ra, rb, za, zb;
  const double* bgr;
};
struct PolygonItem {
  Eigen::Vector2d v[kBladeVertices];
  int n;
  double z;
  const double* bgr;
};
struct Item {
  int kind;  // 0 capsule, 1 polygon, 2 ball
  int index;
  double depth;
};

cv::Mat SceneImage(const perception::CameraModel& camera, const models::TableConfig& table,
                   const BallImageConfig& config, cv::Mat* depth) {
  config.Check();
  cv::Mat bgr;
  RenderStaticScene(camera, table, config, static_cast<uint64_t>(config.scene_seed), &bgr, depth);
  return bgr;
}

// A lens polynomial is only valid over the field it was calibrated on: beyond it, r (1 + k1 r²
// + …) turns back and far off-axis points (the opponent beside camera 3) land inside the image.
// The largest valid normalised radius: 1.2 × the image corners' (undistorted), and below the
// first r where d/dr of the distorted radius drops under 0.1.
double ValidRadius(const perception::CameraModel& cam) {
  double corner = 0;
  for (const double u : {0.0, cam.width - 1.0})
    for (const double v : {0.0, cam.height - 1.0}) corner = std::max(corner, cam.Undistort(Eigen::Vector2d(u, v)).norm());
  const double k1 = cam.distortion[0], k2 = cam.distortion[1], k3 = cam.distortion[4];
  double r = 0;
  for (; r < 1.2 * corner; r += 1e-3) {
    const double r2 = r * r;
    if (1 + 3 * k1 * r2 + 5 * k2 * r2 * r2 + 7 * k3 * r2 * r2 * r2 < 0.1) break;
  }
  return r;
}

}  // namespace

BallCameraRenderer::BallCameraRenderer(const perception::CameraModel& camera, const models::TableConfig& table,
                                       double ball_radius, const BallImageConfig& config, uint64_t seed,
                                       const CameraFaultPlan& faults, uint64_t fault_seed)
    : camera_(camera),
      table_(table),
      ball_radius_(ball_radius),
      config_(config),
      scene_(SceneImage(camera, table, config, &depth_)),
      exposed_(scene_.clone()),
      frame_(scene_.clone()),
      noise_(config.noise_sigma, config.gain_drift_per_sqrt_s, config.gain_limit, seed),
      canvas_(&frame_, &depth_, &noise_),
      sprite_(config.supersample),
      valid_radius_(ValidRadius(camera)),
      faults_(faults, fault_seed) {
  if (!(ball_radius > 0)) throw std::invalid_argument("BallCameraRenderer: ball_radius must be > 0");
  if (3 * camera.width > SensorNoise::kMaxRun)
    throw std::invalid_argument("BallCameraRenderer: camera.width exceeds the noise bank's longest run");
  ExposeRows(0, scene_.rows, nullptr, 0);
}

bool BallCameraRenderer::ProjectPoint(const Eigen::Vector3d& world, Eigen::Vector2d* pixel) const {
  const Eigen::Vector3d c = camera_.R * world + camera_.t;
  if (c.z() <= 1e-6) return false;
  const Eigen::Vector2d n(c.x() / c.z(), c.y() / c.z());
  const double r = n.norm();
  if (r <= valid_radius_) return camera_.Project(world, pixel);
  // Beyond: the image of the valid radius in the same direction, pushed out radially.
  const Eigen::Vector2d d = camera_.Distort(n * (valid_radius_ / r));
  const Eigen::Vector2d centre(camera_.cx, camera_.cy);
  *pixel = centre + (r / valid_radius_) * (Eigen::Vector2d(camera_.fx * d.x() + camera_.cx, camera_.fy * d.y() + camera_.cy) - centre);
  return true;
}

// exposed = gain · scene + fresh noise, copied into the frame except where `keep` rectangles
// hold moving parts that stay in the frame (the figure when it is not redrawn).
void BallCameraRenderer::ExposeRows(int y0, int y1, const PixelRect* keep, int n_keep) {
  const int g = static_cast<int>(std::lround(noise_.gain() * 256));
  const int n = 3 * scene_.cols;
  for (int y = y0; y < y1; ++y) {
    const uchar* s = scene_.ptr<uchar>(y);
    uchar* e = exposed_.ptr<uchar>(y);
    const int8_t* nz = noise_.Samples(n);
    for (int i = 0; i < n; ++i) e[i] = static_cast<uchar>(std::clamp(((s[i] * g + 128) >> 8) + nz[i], 0, 255));
    // The kept columns of this row, sorted; the gaps between them are copied.
    int lo[kMaxDirty], hi[kMaxDirty], m = 0;
    for (int k = 0; k < n_keep; ++k) {
      if (y < keep[k].y0 || y >= keep[k].y1) continue;
      int j = m++;
      for (; j > 0 && lo[j - 1] > keep[k].x0; --j) lo[j] = lo[j - 1], hi[j] = hi[j - 1];
      lo[j] = keep[k].x0, hi[j] = keep[k].x1;
    }
    int x = 0;
    for (int k = 0; k <= m; ++k) {
      const int gap_end = k < m ? lo[k] : scene_.cols;
      if (gap_end > x) std::memcpy(frame_.ptr<uchar>(y) + 3 * x, e + 3 * x, 3 * (gap_end - x));
      if (k < m) x = std::max(x, hi[k]);
    }
  }
}

bool BallCameraRenderer::Render(double t, const Eigen::Vector3d& ball_pos, const Eigen::Vector3d& ball_vel,
                                bool ball_present, const OpponentFigure* figure,
                                const sim::RacketState* opponent_racket, const cv::Mat** image) {
  *image = nullptr;
  bool has_blob = false;
  FalseBlob blob;
  const CameraFaultState::Fate fate = faults_.Next(t, &has_blob, &blob);
  if (fate == CameraFaultState::Fate::kFrozen) {
    // The last delivered frame is still in the buffer (a dropped frame draws nothing).
    if (!delivered_) return false;
    *image = &frame_;
    return true;
  }
  ball_info_ = BallRenderInfo{};
  if ((config_.dead_after_s >= 0 && t >= config_.dead_after_s) || fate == CameraFaultState::Fate::kDead) return false;
  canvas_.set_gain(noise_.AdvanceGain(first_ ? 0.0 : t - last_t_));
  first_ = false;
  last_t_ = t;
  if (config_.frame_drop_probability > 0 && noise_.Uniform01() < config_.frame_drop_probability) {
    ++dropped_;
    return false;
  }
  // A burst's frame takes the ordinary drop's draw too: the drops of a clean camera stay where they were.
  if (fate == CameraFaultState::Fate::kBurst) return false;
  delivered_ = true;
  BallSample blob_sample;
  if (has_blob) {
    blob_sample.centre = Eigen::Vector2d(blob.u * (camera_.width - 1), blob.v * (camera_.height - 1));
    blob_sample.radius_px = camera_.fx * ball_radius_ / blob.depth_m;
    blob_sample.depth = 0.06;  // in front of the whole static scene: never hidden
  }
  DrawMoving(ball_pos, ball_vel, ball_present, figure, opponent_racket, has_blob ? &blob_sample : nullptr);
  *image = &frame_;
  return true;
}

void BallCameraRenderer::DrawMoving(const Eigen::Vector3d& ball_pos, const Eigen::Vector3d& ball_vel,
                                    bool ball_present, const OpponentFigure* figure,
                                    const sim::RacketState* racket, const BallSample* blob) {
  CapsuleItem caps[kMaxCapsules];
  PolygonItem polys[kMaxPolygons];
  Item items[kMaxCapsules + kMaxPolygons + 1];
  int n_caps = 0, n_polys = 0, n_items = 0;
  const Eigen::Vector3d C = camera_.Center();

  // A capsule of world radius r from a to b, if both ends are in front of the camera.
  auto capsule = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, const Bgr& bgr) {
    CapsuleItem c;
    c.za = Depth(a), c.zb = Depth(b);
    if (n_caps >= kMaxCapsules || c.za < 0.05 || c.zb < 0.05) return;
    if (!ProjectPoint(a, &c.a) || !ProjectPoint(b, &c.b)) return;
    c.ra = camera_.fx * r / c.za, c.rb = camera_.fx * r / c.zb, c.bgr = bgr.data();
    caps[n_caps] = c;
    items[n_items++] = {0, n_caps++, 0.5 * (c.za + c.zb)};
  };
  // A flat disc of radius r around `centre` with unit axes e1, e2 spanning its plane.
  auto disc = [&](const Eigen::Vector3d& centre, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, double r,
                  int vertices, const Bgr& bgr) {
    if (n_polys >= kMaxPolygons) return;
    PolygonItem& p = polys[n_polys];
    p.n = vertices, p.z = Depth(centre), p.bgr = bgr.data();
    for (int i = 0; i < vertices; ++i) {
      const double a = 2 * M_PI * i / vertices;
      const Eigen::Vector3d q = centre + r * (std::cos(a) * e1 + std::sin(a) * e2);
      if (Depth(q) < 0.05 || !ProjectPoint(q, &p.v[i])) return;
    }
    items[n_items++] = {1, n_polys++, p.z};
  };

  if (config_.draw_opponent && figure) {
    const OpponentFigure& f = *figure;
    const Eigen::Vector3d side(0, 0.11, 0);
    for (const double s : {-1.0, 1.0}) {
      const Eigen::Vector3d hip = f.hip + s * side;
      capsule(hip, Eigen::Vector3d(hip.x(), hip.y() + 0.02 * s, 0.06), 0.07, config_.trousers_bgr);
    }
    capsule(f.hip, f.neck, f.torso_radius, config_.shirt_bgr);
    capsule(f.head, f.head, f.head_radius, config_.skin_bgr);
    capsule(f.neck, f.shoulder, f.arm_radius, config_.shirt_bgr);
    capsule(f.shoulder, f.elbow, f.arm_radius * 1.1, config_.shirt_bgr);
    capsule(f.elbow, f.hand, f.arm_radius, config_.skin_bgr);
    if (config_.moving_distractors) {
      // An orange wristband a little up the forearm, and a logo on the chest facing −x.
      const Eigen::Vector3d up_arm = (f.elbow - f.hand).normalized();
      capsule(f.hand + 0.05 * up_arm, f.hand + 0.09 * up_arm, f.arm_radius * 1.15, config_.distractor_bgr);
      const Eigen::Vector3d logo = f.hip + 0.65 * (f.neck - f.hip) - Eigen::Vector3d(f.torso_radius + 0.002, 0, 0);
      if ((C - logo).x() < 0)
        disc(logo, Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), 0.025, kLogoVertices, config_.distractor_bgr);
    }
  }
  if (config_.draw_opponent && racket) {
    const Eigen::Matrix3d Rr = racket->orientation.toRotationMatrix();
    const Eigen::Vector3d n = Rr.col(2);
    const bool red_side = n.dot(C - racket->center) > 0;
    disc(racket->center, Rr.col(0), Rr.col(1), models::RacketGeometry{}.radius, kBladeVertices,
         red_side ? config_.blade_red_bgr : config_.blade_black_bgr);
    if (figure) capsule(figure->handle_root, figure->hand, 0.014, config_.handle_bgr);
  }

  // The ball's sub-exposure positions p(t + s), s evenly over [−e/2, e/2].
  BallSample samples[64];
  int n_samples = 0;
  if (ball_present && Depth(ball_pos) > 0.05) {
    Eigen::Vector2d c0, c1;
    const double half = 0.5 * config_.exposure_s;
    int k = 1;
    if (config_.motion_blur && half > 0 && ProjectPoint(ball_pos - half * ball_vel, &c0) &&
        ProjectPoint(ball_pos + half * ball_vel, &c1))
      k = std::clamp(static_cast<int>(std::ceil((c1 - c0).norm() / config_.blur_step_px)) + 1, 1,
                     config_.max_blur_samples);
    for (int i = 0; i < k; ++i) {
      const double s = k == 1 ? 0.0 : config_.exposure_s * ((i + 0.5) / k - 0.5);
      const Eigen::Vector3d p = ball_pos + s * ball_vel;
      BallSample& b = samples[n_samples];
      b.depth = Depth(p);
      if (b.depth < 0.05 || !ProjectPoint(p, &b.centre)) continue;
      b.radius_px = camera_.fx * ball_radius_ / b.depth;
      ++n_samples;
    }
    if (n_samples > 0 && ProjectPoint(ball_pos, &ball_info_.centre_px)) {
      ball_info_.radius_px = camera_.fx * ball_radius_ / Depth(ball_pos);
      items[n_items++] = {2, 0, Depth(ball_pos)};
    }
  }

  for (int i = 1; i < n_items; ++i)  // insertion sort, far to near
    for (int j = i; j > 0 && items[j].depth > items[j - 1].depth; --j) std::swap(items[j], items[j - 1]);

  // The figure (everything but the ball) is redrawn only when some projected point or radius
  // of it moved by figure_redraw_px, or when the ball's rectangle (last frame's or this one's)
  // touches it — restoring or drawing the ball there needs the figure drawn again on top.
  std::array<double, kFigureKey> key{};
  int n_key = 0;
  for (int i = 0; i < n_caps && n_key + 6 <= kFigureKey; ++i) {
    const CapsuleItem& c = caps[i];
    for (const double v : {c.a.x(), c.a.y(), c.b.x(), c.b.y(), c.ra, c.rb}) key[n_key++] = v;
  }
  for (int i = 0; i < n_polys; ++i)
    for (int q = 0; q < 4 && n_key + 2 <= kFigureKey; ++q) {
      const Eigen::Vector2d& v = polys[i].v[q * polys[i].n / 4];
      key[n_key++] = v.x(), key[n_key++] = v.y();
    }
  bool redraw = n_key != n_figure_key_;
  for (int i = 0; i < n_key && !redraw; ++i) redraw = std::abs(key[i] - figure_key_[i]) > config_.figure_redraw_px;
  PixelRect ball_box;
  if (n_samples > 0) {
    double xlo = 1e9, ylo = 1e9, xhi = -1e9, yhi = -1e9;
    for (int k = 0; k < n_samples; ++k) {
      const double r = samples[k].radius_px;
      xlo = std::min(xlo, samples[k].centre.x() - r), xhi = std::max(xhi, samples[k].centre.x() + r);
      ylo = std::min(ylo, samples[k].centre.y() - r), yhi = std::max(yhi, samples[k].centre.y() + r);
    }
    ball_box = PixelRect::Around(xlo - 2, ylo - 2, xhi + 2, yhi + 2, scene_.cols, scene_.rows);
  }
  PixelRect blob_box;
  if (blob)
    blob_box = PixelRect::Around(blob->centre.x() - blob->radius_px - 2, blob->centre.y() - blob->radius_px - 2,
                                 blob->centre.x() + blob->radius_px + 2, blob->centre.y() + blob->radius_px + 2,
                                 scene_.cols, scene_.rows);
  auto overlap = [](const PixelRect& a, const PixelRect& b) {
    return !a.empty() && !b.empty() && a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
  };
  for (int i = 0; i < n_figure_rects_ && !redraw; ++i)
    redraw = overlap(figure_rects_[i], ball_box) || overlap(figure_rects_[i], ball_rect_) ||
             overlap(figure_rects_[i], blob_box) || overlap(figure_rects_[i], blob_rect_);

  auto restore = [&](const PixelRect& r) {
    if (r.empty()) return;  // e.g. a ball beside the image
    for (int y = r.y0; y < r.y1; ++y)
      std::memcpy(frame_.ptr<uchar>(y) + 3 * r.x0, exposed_.ptr<uchar>(y) + 3 * r.x0, 3 * (r.x1 - r.x0));
  };
  restore(ball_rect_);
  ball_rect_ = PixelRect{};
  restore(blob_rect_);
  blob_rect_ = PixelRect{};
  const int band_end = std::min(scene_.rows, band_row_ + config_.gain_band_rows);
  ExposeRows(band_row_, band_end, figure_rects_.data(), redraw ? 0 : n_figure_rects_);
  band_row_ = band_end >= scene_.rows ? 0 : band_end;
  if (redraw) {
    for (int i = 0; i < n_figure_rects_; ++i) restore(figure_rects_[i]);
    n_figure_rects_ = 0;
    n_figure_key_ = n_key;
    figure_key_ = key;
    ++figure_redraws_;
  }

  const Eigen::Vector3d light_cam = camera_.R * Eigen::Vector3d::UnitZ();
  for (int i = 0; i < n_items; ++i) {
    const Item& it = items[i];
    if (it.kind == 2) {
      ball_rect_ = sprite_.Draw(samples, n_samples, light_cam, config_.ball_bgr.data(), config_.ambient,
                                config_.diffuse, &canvas_, &ball_info_.visible_fraction);
      ball_info_.drawn = !ball_rect_.empty();
      continue;
    }
    if (!redraw) continue;
    PixelRect r;
    if (it.kind == 0) {
      const CapsuleItem& c = caps[it.index];
      r = canvas_.Capsule(c.a, c.ra, c.za, c.b, c.rb, c.zb, c.bgr);
    } else {
      const PolygonItem& p = polys[it.index];
      r = canvas_.ConvexPolygon(p.v, p.n, p.z, p.bgr);
    }
    if (!r.empty() && n_figure_rects_ < kMaxDirty) figure_rects_[n_figure_rects_++] = r;
  }
  if (blob) {
    double visible = 0;
    blob_rect_ = sprite_.Draw(blob, 1, light_cam, config_.ball_bgr.data(), config_.ambient, config_.diffuse, &canvas_,
                              &visible);
  }
}

}  // namespace ttbot::sim
