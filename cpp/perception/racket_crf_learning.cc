#include "perception/racket_crf_learning.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>

namespace ttbot::perception {

RacketCrfTrainingSet::RacketCrfTrainingSet(int window_px, int step_px, int max_displacement_px)
    : window_px_(window_px), step_px_(step_px), D_(max_displacement_px / std::max(1, step_px)) {
  if (step_px < 1 || window_px % step_px != 0) throw std::invalid_argument("window_px: must be a multiple of step_px");
}

void RacketCrfTrainingSet::Add(RacketCrfSequence s) {
  if (s.colour.size() != s.label.size() || s.colour.empty())
    throw std::invalid_argument("sequence: needs one label per frame");
  const CrfGrid g = CrfGrid::For(s.roi.width, s.roi.height, step_px_, window_px_ / step_px_);
  for (std::size_t t = 0; t < s.label.size(); ++t) {
    const Eigen::Vector2i& l = s.label[t];
    if (l.x() < 0 || l.y() < 0 || l.x() >= g.nx || l.y() >= g.ny)
      throw std::invalid_argument("sequence: label " + std::to_string(t) + " lies off the grid");
    if (t > 0 && (l - s.label[t - 1]).cwiseAbs().maxCoeff() > D_)
      throw std::invalid_argument("sequence: label " + std::to_string(t) + " moves beyond max_displacement_px");
    if (s.colour[t].type() != CV_16U || s.colour[t].size() != s.roi.size())
      throw std::invalid_argument("sequence: frame " + std::to_string(t) + " is not a CV_16U image of the roi's size");
  }
  s.bins.clear();
  sequences_.push_back(std::move(s));
  bins_ = 0;
}

void RacketCrfTrainingSet::SetPalette(const ColorPalette& palette) {
  for (auto& s : sequences_) {
    s.bins.resize(s.colour.size());
    for (std::size_t t = 0; t < s.colour.size(); ++t) {
      s.bins[t].create(s.roi.size(), CV_8U);
      for (int y = 0; y < s.roi.height; ++y) {
        const uint16_t* c = s.colour[t].ptr<uint16_t>(y);
        uint8_t* b = s.bins[t].ptr<uint8_t>(y);
        for (int x = 0; x < s.roi.width; ++x) b[x] = static_cast<uint8_t>(palette.BinOfIndex(c[x] & 0x7fff));
      }
    }
  }
  bins_ = palette.size();
}

int RacketCrfTrainingSet::frames() const {
  int n = 0;
  for (const auto& s : sequences_) n += static_cast<int>(s.colour.size());
  return n;
}

double RacketCrfTrainingSet::LogLikelihood(const std::vector<double>& alpha, const std::array<double, 2>& beta,
                                           std::vector<double>* grad_alpha, std::array<double, 2>* grad_beta) const {
  if (grad_alpha) grad_alpha->assign(alpha.size(), 0.0);
  if (grad_beta) *grad_beta = {0.0, 0.0};
  // Sequences are independent: two workers, each with its own gradient accumulators.
  const int n = static_cast<int>(sequences_.size());
  struct Part {
    double ll = 0.0;
    std::vector<double> ga;
    std::array<double, 2> gb = {0.0, 0.0};
  };
  Part parts[2];
  auto work = [&](int w) {
    for (int s = w; s < n; s += 2)
      parts[w].ll += SequenceLogLikelihood(s, alpha, beta, grad_alpha ? &parts[w].ga : nullptr,
                                           grad_beta ? &parts[w].gb : nullptr);
  };
  std::thread second(work, 1);
  work(0);
  second.join();
  for (const Part& p : parts) {
    if (grad_alpha)
      for (std::size_t k = 0; k < p.ga.size(); ++k) (*grad_alpha)[k] += p.ga[k];
    if (grad_beta) (*grad_beta)[0] += p.gb[0], (*grad_beta)[1] += p.gb[1];
  }
  return parts[0].ll + parts[1].ll;
}

double RacketCrfTrainingSet::SequenceLogLikelihood(int si, const std::vector<double>& alpha,
                                                   const std::array<double, 2>& beta, std::vector<double>* grad_alpha,
                                                   std::array<double, 2>* grad_beta, double* log_z_out) const {
  if (bins_ == 0) throw std::invalid_argument("RacketCrfTrainingSet: SetPalette first");
  if (static_cast<int>(alpha.size()) != bins_)
    throw std::invalid_argument("alpha: has " + std::to_string(alpha.size()) + " weights for " +
                                std::to_string(bins_) + " bins");
  if (grad_alpha && static_cast<int>(grad_alpha->size()) != bins_) grad_alpha->assign(bins_, 0.0);
  const RacketCrfSequence& s = sequences_.at(si);
  const CrfGrid g = CrfGrid::For(s.roi.width, s.roi.height, step_px_, window_px_ / step_px_);
  const int n = g.size(), T = static_cast<int>(s.bins.size()), D = D_, K = 2 * D + 1, st = g.step;
  std::vector<double> kx(K), ky(K), kx2(K), ky2(K);
  for (int d = -D; d <= D; ++d) {
    kx[d + D] = std::exp(beta[0] * d * d);
    ky[d + D] = std::exp(beta[1] * d * d);
    kx2[d + D] = kx[d + D] * d * d;
    ky2[d + D] = ky[d + D] * d * d;
  }
  std::vector<double> cells(g.cells()), integral((g.cells_x + 1) * (g.cells_y + 1)), tmp(n), conv(n);
  std::vector<double> u(static_cast<std::size_t>(T) * n), phi(u.size()), a(u.size()), b(u.size()), c(T);
  double log_z = 0.0, score = 0.0;
  // Unary terms and forward pass.
  for (int t = 0; t < T; ++t) {
    std::fill(cells.begin(), cells.end(), 0.0);
    for (int y = 0; y < g.cells_y * st; ++y) {
      const uint8_t* p = s.bins[t].ptr<uint8_t>(y);
      double* cr = cells.data() + (y / st) * g.cells_x;
      for (int x = 0; x < g.cells_x * st; ++x) cr[x / st] += alpha[p[x]];
    }
    double* ut = u.data() + t * n;
    WindowMeans(g, cells.data(), integral.data(), ut);
    const double m = *std::max_element(ut, ut + n);
    double* ph = phi.data() + t * n;
    double* at = a.data() + t * n;
    if (t > 0) SeparableConvolve(a.data() + (t - 1) * n, g.nx, g.ny, kx.data(), ky.data(), D, tmp.data(), conv.data());
    double sum = 0.0;
    for (int k = 0; k < n; ++k) {
      ph[k] = std::exp(ut[k] - m);
      sum += (at[k] = ph[k] * (t > 0 ? conv[k] : 1.0));
    }
    c[t] = sum;
    for (int k = 0; k < n; ++k) at[k] /= sum;
    log_z += std::log(sum) + m;
    const Eigen::Vector2i& l = s.label[t];
    score += ut[l.y() * g.nx + l.x()];
    if (t > 0) {
      const Eigen::Vector2i d = l - s.label[t - 1];
      score += beta[0] * d.x() * d.x() + beta[1] * d.y() * d.y();
    }
  }
  if (log_z_out) *log_z_out = log_z;
  const double ll = score - log_z;
  if (!grad_alpha && !grad_beta) return ll;

  // Backward pass.
  std::fill(b.begin() + (T - 1) * n, b.end(), 1.0);
  for (int t = T - 1; t > 0; --t) {
    const double* ph = phi.data() + t * n;
    const double* bt = b.data() + t * n;
    for (int k = 0; k < n; ++k) tmp[k] = ph[k] * bt[k] / c[t];  // ψ is even: correlation = convolution
    std::vector<double>& w = conv;
    std::copy(tmp.begin(), tmp.end(), w.begin());
    SeparableConvolve(w.data(), g.nx, g.ny, kx.data(), ky.data(), D, tmp.data(), b.data() + (t - 1) * n);
  }
  std::vector<double> gamma(n), cell_w(g.cells()), integ_theta((g.nx + 1) * (g.ny + 1)), wb(n);
  const double inv_area = 1.0 / g.window_area_px();
  for (int t = 0; t < T; ++t) {
    const double* at = a.data() + t * n;
    const double* bt = b.data() + t * n;
    const Eigen::Vector2i& l = s.label[t];
    if (grad_alpha) {
      for (int k = 0; k < n; ++k) gamma[k] = at[k] * bt[k];
      BackProjectWindows(g, gamma.data(), integ_theta.data(), cell_w.data());
      // Empirical features of the labelled window and expected features under γ_t.
      const int x0 = l.x() * st, y0 = l.y() * st;
      for (int y = 0; y < g.cells_y * st; ++y) {
        const uint8_t* p = s.bins[t].ptr<uint8_t>(y);
        const double* cw = cell_w.data() + (y / st) * g.cells_x;
        const bool in_rows = y >= y0 && y < y0 + window_px_;
        for (int x = 0; x < g.cells_x * st; ++x) {
          double v = -cw[x / st];
          if (in_rows && x >= x0 && x < x0 + window_px_) v += 1.0;
          (*grad_alpha)[p[x]] += v * inv_area;
        }
      }
    }
    if (grad_beta && t > 0) {
      const Eigen::Vector2i d = l - s.label[t - 1];
      (*grad_beta)[0] += d.x() * d.x();
      (*grad_beta)[1] += d.y() * d.y();
      const double* ph = phi.data() + t * n;
      for (int k = 0; k < n; ++k) wb[k] = ph[k] * bt[k] / c[t];
      const double* prev = a.data() + (t - 1) * n;
      SeparableConvolve(prev, g.nx, g.ny, kx2.data(), ky.data(), D, tmp.data(), conv.data());
      double ex = 0.0, ey = 0.0;
      for (int k = 0; k < n; ++k) ex += wb[k] * conv[k];
      SeparableConvolve(prev, g.nx, g.ny, kx.data(), ky2.data(), D, tmp.data(), conv.data());
      for (int k = 0; k < n; ++k) ey += wb[k] * conv[k];
      (*grad_beta)[0] -= ex;
      (*grad_beta)[1] -= ey;
    }
  }
  return ll;
}

Eigen::MatrixXd RacketCrfTrainingSet::FaceCounts() const {
  Eigen::MatrixXd counts = Eigen::MatrixXd::Zero(std::max(bins_, 1), 2);
  for (const auto& s : sequences_)
    for (std::size_t t = 0; t < s.bins.size(); ++t) {
      const int x0 = s.label[t].x() * step_px_, y0 = s.label[t].y() * step_px_;
      for (int y = y0; y < y0 + window_px_; ++y) {
        const uint16_t* c = s.colour[t].ptr<uint16_t>(y);
        const uint8_t* b = s.bins[t].ptr<uint8_t>(y);
        for (int x = x0; x < x0 + window_px_; ++x) counts(b[x], (c[x] & RacketCrfSequence::kFaceBit) ? 0 : 1) += 1;
      }
    }
  return counts;
}

}  // namespace ttbot::perception
