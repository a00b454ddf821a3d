#include "sim/imaging/hall_background.h"

#include <cmath>
#include <limits>
#include <vector>

#include "common/random.h"

namespace ttbot::sim {

namespace {

using Bgr = OpponentImageConfig::Bgr;

// A coloured rectangle on one of the hall's surfaces, in that surface's 2-D coordinates.
struct Clutter {
  int surface;  // 0 barrier x = +4, 1 wall x = +6, 2 side barriers, 3 floor
  double a0, a1, b0, b1;
  Bgr colour;
};

Bgr HsvToBgr(double h, double s, double v) {
  const double c = v * s, hp = std::fmod(h, 360.0) / 60.0, x = c * (1 - std::abs(std::fmod(hp, 2.0) - 1));
  double r = 0, g = 0, b = 0;
  if (hp < 1) r = c, g = x;
  else if (hp < 2) r = x, g = c;
  else if (hp < 3) g = c, b = x;
  else if (hp < 4) g = x, b = c;
  else if (hp < 5) r = x, b = c;
  else r = c, b = x;
  const double m = v - c;
  return {255 * (b + m), 255 * (g + m), 255 * (r + m)};
}

std::vector<Clutter> DrawClutter(const OpponentImageConfig& config, common::Rng* rng) {
  std::vector<Clutter> out;
  for (int k = 0; k < config.clutter_objects; ++k) {
    Clutter c;
    const double u = rng->Uniform01();
    c.surface = u < 0.4 ? 0 : u < 0.6 ? 1 : u < 0.75 ? 2 : 3;
    const double w = rng->Uniform(0.1, 0.8), h = rng->Uniform(0.1, 0.6);
    const double a = rng->Uniform(-3.5, 3.5);
    const double b = c.surface == 3 ? rng->Uniform(1.6, 3.9) : rng->Uniform(0.0, c.surface == 1 ? 2.5 : 0.6);
    c.a0 = a, c.a1 = a + w, c.b0 = b, c.b1 = b + h;
    const bool reddish = rng->Uniform01() < config.reddish_clutter_fraction;
    // Reddish: the rubber's hue, but pinker (less saturated) or darker (maroon) than the rubber, so
    // that colour alone can, with learnt weights, tell them apart (a poster in the rubber's exact
    // colour would defeat any colour-histogram tracker, the paper's included).
    const bool pink = rng->Uniform01() < 0.5;
    c.colour = reddish ? HsvToBgr(rng->Uniform(345, 375), pink ? rng->Uniform(0.3, 0.55) : rng->Uniform(0.6, 0.9),
                                  pink ? rng->Uniform(0.6, 0.95) : rng->Uniform(0.3, 0.5))
                       : HsvToBgr(rng->Uniform(20, 330), rng->Uniform(0.0, 0.9), rng->Uniform(0.15, 0.95));
    out.push_back(c);
  }
  return out;
}

}  // namespace

cv::Mat RenderHallBackground(const perception::CameraModel& camera, const models::TableConfig& table,
                             const OpponentImageConfig& config, uint64_t seed) {
  common::Rng rng(seed);
  const std::vector<Clutter> clutter = DrawClutter(config, &rng);
  cv::Mat img(camera.height, camera.width, CV_8UC3);
  const Eigen::Vector3d o = camera.Center();
  const Eigen::Matrix3d Rt = camera.R.transpose();
  const double inf = std::numeric_limits<double>::infinity();

  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector2d xn = camera.Undistort(Eigen::Vector2d(u, v));
      const Eigen::Vector3d d = Rt * Eigen::Vector3d(xn.x(), xn.y(), 1.0);
      double best = inf;
      Bgr colour = config.wall;
      // A candidate surface at ray parameter t, coloured by `paint` at the hit point.
      auto consider = [&](double t, auto&& paint) {
        if (t > 1e-6 && t < best) {
          const Eigen::Vector3d p = o + t * d;
          Bgr c;
          if (paint(p, &c)) best = t, colour = c;
        }
      };
      auto clutter_on = [&](int surface, double a, double b, Bgr* c) {
        for (const Clutter& k : clutter)
          if (k.surface == surface && a >= k.a0 && a <= k.a1 && b >= k.b0 && b <= k.b1) {
            *c = k.colour;
            return true;
          }
        return false;
      };
      const double L = table.half_length(), W = table.half_width(), H = table.height;
      if (std::abs(d.z()) > 1e-12) {
        consider((H - o.z()) / d.z(), [&](const Eigen::Vector3d& p, Bgr* c) {
          if (std::abs(p.x()) > L || std::abs(p.y()) > W) return false;
          const bool line = std::abs(p.x()) > L - 0.02 || std::abs(p.y()) > W - 0.02 || std::abs(p.y()) < 0.0015;
          *c = line ? config.table_line : config.table_top;
          return true;
        });
        consider(-o.z() / d.z(), [&](const Eigen::Vector3d& p, Bgr* c) {
          if (!clutter_on(3, p.y(), std::abs(p.x()), c)) *c = config.floor;
          return true;
        });
      }
      if (std::abs(d.x()) > 1e-12) {
        for (double sx : {-1.0, 1.0}) {  // table ends (the top's thickness)
          consider((sx * L - o.x()) / d.x(), [&](const Eigen::Vector3d& p, Bgr* c) {
            if (std::abs(p.y()) > W || p.z() > H || p.z() < H - table.thickness) return false;
            *c = config.table_line;
            return true;
          });
          consider((sx * 4.0 - o.x()) / d.x(), [&](const Eigen::Vector3d& p, Bgr* c) {
            if (std::abs(p.y()) > 3.5 || p.z() > 0.7 || p.z() < 0) return false;
            if (!clutter_on(0, p.y(), p.z(), c)) *c = config.barrier;
            return true;
          });
          consider((sx * 6.0 - o.x()) / d.x(), [&](const Eigen::Vector3d& p, Bgr* c) {
            if (p.z() < 0 || p.z() > 6) return false;
            if (!clutter_on(1, p.y(), p.z(), c)) *c = config.wall;
            return true;
          });
        }
      }
      if (std::abs(d.y()) > 1e-12) {
        for (double sy : {-1.0, 1.0}) {
          consider((sy * W - o.y()) / d.y(), [&](const Eigen::Vector3d& p, Bgr* c) {  // table sides
            if (std::abs(p.x()) > L || p.z() > H || p.z() < H - table.thickness) return false;
            *c = config.table_line;
            return true;
          });
          consider((sy * 3.5 - o.y()) / d.y(), [&](const Eigen::Vector3d& p, Bgr* c) {
            if (std::abs(p.x()) > 4.0 || p.z() > 0.7 || p.z() < 0) return false;
            if (!clutter_on(2, p.x(), p.z(), c)) *c = config.barrier;
            return true;
          });
          consider((sy * 5.0 - o.y()) / d.y(), [&](const Eigen::Vector3d& p, Bgr* c) {
            if (p.z() < 0 || p.z() > 6) return false;
            *c = config.wall;
            return true;
          });
        }
      }
      // The net, half transparent, in front of whatever the ray met.
      if (std::abs(d.x()) > 1e-12) {
        const double t = -o.x() / d.x();
        const Eigen::Vector3d p = o + t * d;
        if (t > 0 && t < best && std::abs(p.y()) <= table.net_half_width() && p.z() >= H && p.z() <= table.net_top())
          for (int k = 0; k < 3; ++k) colour[k] = 0.5 * colour[k] + 0.5 * config.net[k];
      }
      cv::Vec3b& px = img.at<cv::Vec3b>(v, u);
      for (int k = 0; k < 3; ++k)
        px[k] = cv::saturate_cast<uint8_t>(colour[k] + rng.Normal(0.0, config.static_noise_sigma));
    }
  }
  return img;
}

}  // namespace ttbot::sim
