#include "perception/racket_stereo.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ttbot::perception {

void RacketStereoConfig::Check() const {
  auto fail = [](const char* field, const std::string& why) {
    throw std::invalid_argument(std::string("RacketStereoConfig.") + field + ": " + why);
  };
  if (lines_per_pair < 1) fail("lines_per_pair", "must be >= 1");
  if (!(line_inset >= 0 && line_inset < 0.5)) fail("line_inset", "must lie in [0, 0.5)");
  if (!(sample_step_px > 0)) fail("sample_step_px", "must be > 0");
  if (!(min_run_px >= 0)) fail("min_run_px", "must be >= 0");
  if (!(conic_snap_px >= 0)) fail("conic_snap_px", "must be >= 0");
  if (!(conic_outlier_px > 0)) fail("conic_outlier_px", "must be > 0");
}

RacketStereo::RacketStereo(const CameraModel* cameras, int n_cameras, const RacketStereoConfig& config)
    : n_(n_cameras), config_(config) {
  if (n_cameras < 2 || n_cameras > kMaxCameras)
    throw std::invalid_argument("RacketStereo: n_cameras must be 2.." + std::to_string(kMaxCameras));
  config_.Check();
  for (int i = 0; i < n_cameras; ++i) cameras_[i] = cameras[i];
}

double SampleMask(const RacketView& view, const Eigen::Vector2d& pixel) {
  const cv::Mat& m = *view.mask;
  const double u = pixel.x() - view.window.x, v = pixel.y() - view.window.y;
  if (!(u > -1.0 && v > -1.0 && u < m.cols && v < m.rows)) return 0.0;
  const int i = static_cast<int>(std::floor(u)), j = static_cast<int>(std::floor(v));
  const double fu = u - i, fv = v - j;
  auto at = [&](int x, int y) -> double {
    return (x >= 0 && y >= 0 && x < m.cols && y < m.rows && m.ptr<uint8_t>(y)[x] != 0) ? 1.0 : 0.0;
  };
  return (1 - fv) * ((1 - fu) * at(i, j) + fu * at(i + 1, j)) + fv * ((1 - fu) * at(i, j + 1) + fu * at(i + 1, j + 1));
}

bool MidpointOfRays(const Eigen::Vector3d& ca, const Eigen::Vector3d& da, const Eigen::Vector3d& cb,
                    const Eigen::Vector3d& db, Eigen::Vector3d* point) {
  const Eigen::Vector3d w0 = ca - cb;
  const double a = da.dot(da), b = da.dot(db), c = db.dot(db), d = da.dot(w0), e = db.dot(w0);
  const double den = a * c - b * b;
  if (!(den > 1e-12 * a * c)) return false;
  const double lambda = (b * e - c * d) / den, mu = (a * e - b * d) / den;
  if (!(lambda > 0 && mu > 0)) return false;
  *point = 0.5 * ((ca + lambda * da) + (cb + mu * db));
  return true;
}

void RacketStereo::Summarize(const RacketView& view, MaskSummary* out) const {
  auto fail = [](const char* field, const std::string& why) {
    throw std::invalid_argument(std::string("RacketView.") + field + ": " + why);
  };
  if (view.camera < 0 || view.camera >= n_) fail("camera", "index " + std::to_string(view.camera) + " out of range");
  const CameraModel& cam = cameras_[view.camera];
  if (view.mask == nullptr) fail("mask", "missing");
  if (view.mask->type() != CV_8U) fail("mask", "must be CV_8U");
  if (view.mask->cols != view.window.width || view.mask->rows != view.window.height)
    fail("mask", "size differs from window.size()");
  if (view.window.x < 0 || view.window.y < 0 || view.window.x + view.window.width > cam.width ||
      view.window.y + view.window.height > cam.height || view.window.width < 1 || view.window.height < 1)
    fail("window", "must be non-empty and inside the image");

  const cv::Mat& m = *view.mask;
  out->pixels = 0;
  out->n_extremes = 0;
  double su = 0, sv = 0;
  const int stride = (m.rows + MaskSummary::kMaxRows - 1) / MaskSummary::kMaxRows;
  for (int y = 0; y < m.rows; ++y) {
    const uint8_t* row = m.ptr<uint8_t>(y);
    int lo = -1, hi = -1, count = 0;
    for (int x = 0; x < m.cols; ++x)
      if (row[x]) {
        if (lo < 0) lo = x;
        hi = x;
        ++count;
        su += x;
      }
    out->pixels += count;
    sv += static_cast<double>(count) * y;
    if (lo >= 0 && y % stride == 0) {
      // The outer edges of the outermost pixels bound the racket's extent on this row.
      const double v = view.window.y + y;
      out->extremes[out->n_extremes++] = cam.Undistort(Eigen::Vector2d(view.window.x + lo - 0.5, v));
      out->extremes[out->n_extremes++] = cam.Undistort(Eigen::Vector2d(view.window.x + hi + 0.5, v));
    }
  }
  out->centroid = out->pixels > 0 ? Eigen::Vector2d(view.window.x + su / out->pixels, view.window.y + sv / out->pixels)
                                  : Eigen::Vector2d(view.window.x + 0.5 * (view.window.width - 1),
                                                    view.window.y + 0.5 * (view.window.height - 1));
  // Outline points: the outer ends of each row's and column's outermost runs of ≥ 2 pixels, at the
  // midpoint between the last inside and first outside pixel centre; not at the window's edge.
  out->n_outline = 0;
  auto add = [&](double u, double v) {
    if (out->n_outline < MaskSummary::kMaxOutline) out->outline[out->n_outline++] = cam.Undistort(Eigen::Vector2d(u, v));
  };
  auto on = [&](int x, int y) { return m.ptr<uint8_t>(y)[x] != 0; };
  for (int y = 0; y < m.rows; y += stride) {
    int lo = -1, hi = -1;
    for (int x = 0; x + 1 < m.cols; ++x)
      if (on(x, y) && on(x + 1, y)) { lo = x; break; }
    for (int x = m.cols - 1; x >= 1; --x)
      if (on(x, y) && on(x - 1, y)) { hi = x; break; }
    if (lo > 0) add(view.window.x + lo - 0.5, view.window.y + y);
    if (hi >= 0 && hi < m.cols - 1) add(view.window.x + hi + 0.5, view.window.y + y);
  }
  for (int x = 0; x < m.cols; x += stride) {
    int lo = -1, hi = -1;
    for (int y = 0; y + 1 < m.rows; ++y)
      if (on(x, y) && on(x, y + 1)) { lo = y; break; }
    for (int y = m.rows - 1; y >= 1; --y)
      if (on(x, y) && on(x, y - 1)) { hi = y; break; }
    if (lo > 0) add(view.window.x + x, view.window.y + lo - 0.5);
    if (hi >= 0 && hi < m.rows - 1) add(view.window.x + x, view.window.y + hi + 0.5);
  }
  FitOutline(cam, out);

  // The window's corners and edge midpoints, undistorted, with a 2-pixel margin: a box that
  // holds the window's (curved, once undistorted) outline for clipping the lines.
  const double x0 = view.window.x - 2.0, y0 = view.window.y - 2.0;
  const double x1 = view.window.x + view.window.width + 1.0, y1 = view.window.y + view.window.height + 1.0;
  out->box_lo.setConstant(1e300);
  out->box_hi.setConstant(-1e300);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if (i == 1 && j == 1) continue;
      const Eigen::Vector2d n = cam.Undistort(Eigen::Vector2d(x0 + 0.5 * i * (x1 - x0), y0 + 0.5 * j * (y1 - y0)));
      out->box_lo = out->box_lo.cwiseMin(n);
      out->box_hi = out->box_hi.cwiseMax(n);
    }
}

void RacketStereo::FitOutline(const CameraModel& cam, MaskSummary* s) const {
  s->has_conic = false;
  const int n = s->n_outline;
  if (n < 8) return;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int k = 0; k < n; ++k) mean += s->outline[k];
  mean /= n;
  double spread = 0;
  for (int k = 0; k < n; ++k) spread += (s->outline[k] - mean).squaredNorm();
  const double scale = std::sqrt(spread / n);
  if (!(scale > 0)) return;
  // Sampson distance |Q| / |∇Q| in scaled units, compared with the gate in pixels.
  const double gate = config_.conic_outlier_px / std::min(cam.fx, cam.fy) / scale;
  Eigen::Matrix<double, 6, 1> q;
  auto value = [&](const Eigen::Vector2d& X, double* grad) {
    const double x = X.x(), y = X.y();
    *grad = std::hypot(2 * q[0] * x + q[1] * y + q[3], q[1] * x + 2 * q[2] * y + q[4]);
    return q[0] * x * x + q[1] * x * y + q[2] * y * y + q[3] * x + q[4] * y + q[5];
  };
  for (int pass = 0; pass < 2; ++pass) {
    // With a = 1 − c:  c (y² − x²) + b xy + d x + e y + f = −x².
    Eigen::Matrix<double, 5, 5> AtA = Eigen::Matrix<double, 5, 5>::Zero();
    Eigen::Matrix<double, 5, 1> Atb = Eigen::Matrix<double, 5, 1>::Zero();
    int used = 0;
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d X = (s->outline[k] - mean) / scale;
      if (pass == 1) {
        double grad;
        const double v = value(X, &grad);
        if (!(std::abs(v) <= gate * grad)) continue;
      }
      const double x = X.x(), y = X.y();
      Eigen::Matrix<double, 5, 1> a;
      a << y * y - x * x, x * y, x, y, 1.0;
      AtA += a * a.transpose();
      Atb += a * (-x * x);
      ++used;
    }
    if (used < 8) return;
    const Eigen::Matrix<double, 5, 1> sol = AtA.ldlt().solve(Atb);
    if (!sol.allFinite()) return;
    q << 1 - sol[0], sol[1], sol[0], sol[2], sol[3], sol[4];
  }
  if (!(q[1] * q[1] - 4 * q[0] * q[2] < 0)) return;  // not an ellipse
  s->has_conic = true;
  s->conic = q;
  s->conic_mean = mean;
  s->conic_scale = scale;
}

void RacketStereo::Extremes(const CameraModel& cam, const RacketView& view, const MaskSummary& s,
                            const Eigen::Vector3d& m_cam, bool* first_ok, Eigen::Vector2d* first, bool* last_ok,
                            Eigen::Vector2d* last) const {
  *first_ok = *last_ok = false;
  const double g = std::hypot(m_cam.x(), m_cam.y());
  if (!(g > 1e-12)) return;
  const Eigen::Vector2d nrm(m_cam.x() / g, m_cam.y() / g);
  const Eigen::Vector2d x0 = (-m_cam.z() / g) * nrm;  // the line's point nearest the principal point
  const Eigen::Vector2d d(nrm.y(), -nrm.x());         // (m_y, −m_x): the ray turns positively about m
  // Clip x0 + s d to the window's box (slab method).
  double s0 = -1e300, s1 = 1e300;
  for (int k = 0; k < 2; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (x0[k] < s.box_lo[k] || x0[k] > s.box_hi[k]) return;
      continue;
    }
    double a = (s.box_lo[k] - x0[k]) / d[k], b = (s.box_hi[k] - x0[k]) / d[k];
    if (a > b) std::swap(a, b);
    s0 = std::max(s0, a);
    s1 = std::min(s1, b);
  }
  if (!(s1 > s0)) return;
  const double f = std::min(cam.fx, cam.fy);
  const double step = config_.sample_step_px / f;
  const int samples = static_cast<int>(std::ceil((s1 - s0) / step)) + 1;
  const double ds = (s1 - s0) / (samples - 1);
  const double min_run = config_.min_run_px / f;

  auto value = [&](double sv) {
    const Eigen::Vector2d dn = cam.Distort(x0 + sv * d);
    return SampleMask(view, Eigen::Vector2d(cam.fx * dn.x() + cam.cx, cam.fy * dn.y() + cam.cy));
  };
  bool have_first = false, inside = false, start_ok = false;
  double start = s0, prev_s = s0, prev_v = value(s0);
  inside = prev_v >= 0.5;  // a run that starts at the window's edge has no rim crossing
  double first_s = 0, last_s = 0;
  for (int k = 1; k < samples; ++k) {
    const double sv = s0 + k * ds, v = value(sv);
    const bool now = v >= 0.5;
    if (now != inside) {
      const double cross = prev_s + (0.5 - prev_v) / (v - prev_v) * ds;
      if (now) {
        start = cross, start_ok = true;
      } else if (cross - start >= min_run) {
        if (!have_first) have_first = true, *first_ok = start_ok, first_s = start;
        *last_ok = true, last_s = cross;
      }
      inside = now;
    }
    prev_s = sv, prev_v = v;
  }
  if (inside && s1 - start >= min_run) {  // the last run reaches the window's edge
    if (!have_first) have_first = true, *first_ok = start_ok, first_s = start;
    *last_ok = false;
  }
  // Onto the outline ellipse: Q(X₀ + s D) = A s² + B s + C with X₀ = (x0 − mean)/scale, D = d/scale.
  if (s.has_conic && (*first_ok || *last_ok)) {
    const auto& q = s.conic;
    const Eigen::Vector2d X0 = (x0 - s.conic_mean) / s.conic_scale, D = d / s.conic_scale;
    const double A = q[0] * D.x() * D.x() + q[1] * D.x() * D.y() + q[2] * D.y() * D.y();
    const double B = 2 * q[0] * X0.x() * D.x() + q[1] * (X0.x() * D.y() + X0.y() * D.x()) + 2 * q[2] * X0.y() * D.y() +
                     q[3] * D.x() + q[4] * D.y();
    const double C = q[0] * X0.x() * X0.x() + q[1] * X0.x() * X0.y() + q[2] * X0.y() * X0.y() + q[3] * X0.x() +
                     q[4] * X0.y() + q[5];
    const double disc = B * B - 4 * A * C;
    if (disc > 0 && A != 0) {
      double r1 = (-B - std::sqrt(disc)) / (2 * A), r2 = (-B + std::sqrt(disc)) / (2 * A);
      if (r1 > r2) std::swap(r1, r2);
      const double snap = config_.conic_snap_px / f;
      if (*first_ok && std::abs(r1 - first_s) <= snap) first_s = r1;
      if (*last_ok && std::abs(r2 - last_s) <= snap) last_s = r2;
    }
  }
  if (*first_ok) *first = x0 + first_s * d;
  if (*last_ok) *last = x0 + last_s * d;
}

int RacketStereo::Match(const RacketView& a, const MaskSummary& sa, const RacketView& b, const MaskSummary& sb,
                        Eigen::Vector3d* points, int capacity) const {
  if (a.camera == b.camera || sa.n_extremes == 0 || sb.n_extremes == 0) return 0;
  const CameraModel &ca = cameras_[a.camera], &cb = cameras_[b.camera];
  const Eigen::Vector3d Ca = ca.Center(), Cb = cb.Center();
  const Eigen::Vector3d base = Cb - Ca;
  if (!(base.norm() > 1e-6)) return 0;
  const Eigen::Vector3d bh = base.normalized(), e1 = bh.unitOrthogonal(), e2 = bh.cross(e1);
  // Angle of the pencil plane holding a ray; rays from either centre give the same plane normal
  // b̂ × r, since r_b = r_a − base and b̂ × base = 0.
  auto angle = [&](const Eigen::Vector3d& ray) {
    const Eigen::Vector3d m = bh.cross(ray);
    return std::atan2(m.dot(e2), m.dot(e1));
  };
  auto ray_of = [](const CameraModel& c, const Eigen::Vector2d& n) {
    return Eigen::Vector3d(c.R.transpose() * Eigen::Vector3d(n.x(), n.y(), 1.0));
  };
  const double ref = angle(ray_of(ca, ca.Undistort(sa.centroid)));
  auto wrap = [](double x) { return std::remainder(x, 2 * M_PI); };
  auto range = [&](const CameraModel& c, const MaskSummary& s, double* lo, double* hi) {
    *lo = 1e300, *hi = -1e300;
    for (int k = 0; k < s.n_extremes; ++k) {
      const double t = wrap(angle(ray_of(c, s.extremes[k])) - ref);
      *lo = std::min(*lo, t), *hi = std::max(*hi, t);
    }
  };
  double lo_a, hi_a, lo_b, hi_b;
  range(ca, sa, &lo_a, &hi_a);
  range(cb, sb, &lo_b, &hi_b);
  double lo = std::max(lo_a, lo_b), hi = std::min(hi_a, hi_b);
  if (!(hi > lo)) return 0;
  const double inset = config_.line_inset * (hi - lo);
  lo += inset, hi -= inset;

  int n = 0;
  const int lines = config_.lines_per_pair;
  for (int k = 0; k < lines && n + 2 <= capacity; ++k) {
    const double theta = ref + lo + (k + 0.5) / lines * (hi - lo);
    const Eigen::Vector3d m = std::cos(theta) * e1 + std::sin(theta) * e2;
    bool fa, la, fb, lb;
    Eigen::Vector2d xfa, xla, xfb, xlb;
    Extremes(ca, a, sa, ca.R * m, &fa, &xfa, &la, &xla);
    if (!fa && !la) continue;
    Extremes(cb, b, sb, cb.R * m, &fb, &xfb, &lb, &xlb);
    if (fa && fb && MidpointOfRays(Ca, ray_of(ca, xfa), Cb, ray_of(cb, xfb), &points[n])) ++n;
    if (la && lb && MidpointOfRays(Ca, ray_of(ca, xla), Cb, ray_of(cb, xlb), &points[n])) ++n;
  }
  return n;
}

}  // namespace ttbot::perception
