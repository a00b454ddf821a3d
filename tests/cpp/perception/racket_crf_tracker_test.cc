// The racket CRF (perception/racket_crf_tracker.h, racket_crf_learning.h): the forward pass and
// the training likelihood against brute-force enumeration of the chain on a tiny image, the
// likelihood's gradient against finite differences, tracking of rendered strokes with the
// shipped model against the projected true racket centre, zero allocations per Update, and the
// model file's round trip and errors.
#include "perception/racket_crf_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <vector>

#include "common/yaml_archive.h"
#include "perception/racket_crf_learning.h"
#include "rt/racket_stroke_recorder.h"
#include "support/allocation_counter.h"

namespace ttbot::perception {
namespace {

// Three well separated colours: red, green, blue (BGR) and their HSV centres.
const uint8_t kColours[3][3] = {{20, 20, 220}, {20, 200, 20}, {210, 30, 30}};

RacketTrackerModel TinyModel() {
  RacketTrackerModel m;
  for (const auto& c : kColours) {
    const Eigen::Vector3d hsv = ColorPalette::BgrToHsv(c[0], c[1], c[2]);
    m.palette.push_back({hsv[0], hsv[1], hsv[2]});
  }
  m.alpha = {2.0, -1.0, 0.5};
  m.beta = {-0.3, -0.7};
  m.window_px = 8;  // 2 x 2 cells: windows overlap
  m.step_px = 4;
  m.max_displacement_px = 4;  // one cell: the bound matters on a 4 x 3 grid
  return m;
}

std::vector<cv::Mat> TinyFrames(int n, std::mt19937* rng, std::vector<std::vector<int>>* colour_of_pixel) {
  std::vector<cv::Mat> out;
  std::uniform_int_distribution<int> pick(0, 2);
  for (int f = 0; f < n; ++f) {
    cv::Mat img(16, 20, CV_8UC3);  // 5 x 4 cells → 4 x 3 configurations
    std::vector<int> col;
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        const int k = pick(*rng);
        col.push_back(k);
        img.at<cv::Vec3b>(y, x) = cv::Vec3b(kColours[k][0], kColours[k][1], kColours[k][2]);
      }
    out.push_back(img);
    colour_of_pixel->push_back(col);
  }
  return out;
}

// α·f at configuration (i, j) by direct summation over the window.
double BruteUnary(const RacketTrackerModel& m, const std::vector<int>& col, int i, int j) {
  double s = 0;
  for (int y = j * m.step_px; y < j * m.step_px + m.window_px; ++y)
    for (int x = i * m.step_px; x < i * m.step_px + m.window_px; ++x) s += m.alpha[col[y * 20 + x]];
  return s / (m.window_px * m.window_px);
}

struct Brute {
  std::vector<double> filtered_last;  // P(θ_T | I_1..T)
  double log_z = 0;
  double label_score = 0;
};

// Enumerates every configuration sequence of the chain (4 x 3 configurations, T frames).
Brute Enumerate(const RacketTrackerModel& m, const std::vector<std::vector<int>>& cols,
                const std::vector<Eigen::Vector2i>& labels) {
  const int nx = 4, ny = 3, n = nx * ny, T = static_cast<int>(cols.size()), D = m.max_displacement_cells();
  std::vector<std::vector<double>> u(T, std::vector<double>(n));
  for (int t = 0; t < T; ++t)
    for (int k = 0; k < n; ++k) u[t][k] = BruteUnary(m, cols[t], k % nx, k / nx);
  auto pair = [&](int a, int b, bool* ok) {
    const int dx = b % nx - a % nx, dy = b / nx - a / nx;
    *ok = std::abs(dx) <= D && std::abs(dy) <= D;
    return m.beta[0] * dx * dx + m.beta[1] * dy * dy;
  };
  Brute r;
  r.filtered_last.assign(n, 0.0);
  std::vector<int> seq(T, 0);
  double z = 0;
  for (long code = 0; code < static_cast<long>(std::pow(n, T)); ++code) {
    long c = code;
    for (int t = 0; t < T; ++t) seq[t] = c % n, c /= n;
    double s = 0;
    bool ok = true;
    for (int t = 0; t < T && ok; ++t) {
      s += u[t][seq[t]];
      if (t > 0) s += pair(seq[t - 1], seq[t], &ok);
    }
    if (!ok) continue;
    z += std::exp(s);
    r.filtered_last[seq[T - 1]] += std::exp(s);
  }
  for (double& p : r.filtered_last) p /= z;
  r.log_z = std::log(z);
  for (int t = 0; t < T; ++t) {
    const int k = labels[t].y() * nx + labels[t].x();
    r.label_score += u[t][k];
    if (t > 0) {
      bool ok;
      r.label_score += pair(labels[t - 1].y() * nx + labels[t - 1].x(), k, &ok);
    }
  }
  return r;
}

TEST(RacketCrfTracker, ForwardPassEqualsBruteForceEnumeration) {
  const RacketTrackerModel m = TinyModel();
  std::mt19937 rng(5);
  std::vector<std::vector<int>> cols;
  const std::vector<cv::Mat> frames = TinyFrames(3, &rng, &cols);
  RacketCrfTracker tracker(m, 20, 16);
  ASSERT_EQ(tracker.grid().nx, 4);
  ASSERT_EQ(tracker.grid().ny, 3);
  const std::vector<Eigen::Vector2i> no_labels(3, Eigen::Vector2i(0, 0));
  for (int T = 1; T <= 3; ++T) {
    tracker.Update(frames[T - 1]);
    const std::vector<std::vector<int>> first(cols.begin(), cols.begin() + T);
    const Brute b = Enumerate(m, first, std::vector<Eigen::Vector2i>(no_labels.begin(), no_labels.begin() + T));
    double max_diff = 0;
    for (int k = 0; k < 12; ++k)
      max_diff = std::max(max_diff, std::abs(tracker.marginal().at<double>(k / 4, k % 4) - b.filtered_last[k]));
    EXPECT_LT(max_diff, 1e-9) << "after frame " << T;
    // The MAP window is the brute-force argmax.
    const int best = static_cast<int>(std::max_element(b.filtered_last.begin(), b.filtered_last.end()) -
                                      b.filtered_last.begin());
    EXPECT_EQ(tracker.window(), cv::Rect((best % 4) * 4, (best / 4) * 4, 8, 8));
  }
}

RacketCrfTrainingSet TinyTrainingSet(const RacketTrackerModel& m, const std::vector<cv::Mat>& frames,
                                     const std::vector<Eigen::Vector2i>& labels) {
  RacketCrfTrainingSet set(m.window_px, m.step_px, m.max_displacement_px);
  RacketCrfSequence s;
  s.roi = cv::Rect(0, 0, 20, 16);
  for (const cv::Mat& f : frames) {
    cv::Mat c(16, 20, CV_16U);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 20; ++x) {
        const cv::Vec3b p = f.at<cv::Vec3b>(y, x);
        c.at<uint16_t>(y, x) = static_cast<uint16_t>(ColorPalette::ColourIndex(p[0], p[1], p[2]));
      }
    s.colour.push_back(c);
  }
  s.label = labels;
  set.Add(s);
  set.SetPalette(ColorPalette(m.palette));
  return set;
}

TEST(RacketCrfLearning, LikelihoodEqualsBruteForceAndGradientFiniteDifferences) {
  const RacketTrackerModel m = TinyModel();
  std::mt19937 rng(9);
  std::vector<std::vector<int>> cols;
  const std::vector<cv::Mat> frames = TinyFrames(3, &rng, &cols);
  const std::vector<Eigen::Vector2i> labels = {{1, 1}, {2, 1}, {2, 2}};
  const RacketCrfTrainingSet set = TinyTrainingSet(m, frames, labels);
  std::vector<double> ga;
  std::array<double, 2> gb = {0.0, 0.0};
  double log_z = 0;
  const double ll = set.SequenceLogLikelihood(0, m.alpha, m.beta, &ga, &gb, &log_z);
  const Brute b = Enumerate(m, cols, labels);
  EXPECT_NEAR(log_z, b.log_z, 1e-9);
  EXPECT_NEAR(ll, b.label_score - b.log_z, 1e-9);

  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> ap = m.alpha, am = m.alpha;
    ap[k] += h, am[k] -= h;
    const double fd = (set.LogLikelihood(ap, m.beta, nullptr, nullptr) - set.LogLikelihood(am, m.beta, nullptr, nullptr)) / (2 * h);
    EXPECT_NEAR(ga[k], fd, 1e-6) << "alpha " << k;
  }
  for (int k = 0; k < 2; ++k) {
    std::array<double, 2> bp = m.beta, bm = m.beta;
    bp[k] += h, bm[k] -= h;
    const double fd = (set.LogLikelihood(m.alpha, bp, nullptr, nullptr) - set.LogLikelihood(m.alpha, bm, nullptr, nullptr)) / (2 * h);
    EXPECT_NEAR(gb[k], fd, 1e-6) << "beta " << k;
  }
  // A label that jumps beyond the bounded displacement is refused.
  RacketCrfTrainingSet bad(m.window_px, m.step_px, m.max_displacement_px);
  RacketCrfSequence s = set.sequences()[0];
  s.label[1] = {3, 2};
  s.label[0] = {0, 0};
  EXPECT_THROW(bad.Add(s), std::invalid_argument);
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(RacketCrfTracker, TracksRenderedStrokesWithTheShippedModel) {
  const RacketTrackerModel model = LoadRacketTrackerModel(DefaultRacketTrackerModelPath());
  std::vector<RacketCrfTracker> trackers;
  for (int i = 0; i < 3; ++i) trackers.emplace_back(model, 640, 480);
  rt::RacketRecordingOptions o;
  o.strokes = 3;
  o.seed = 77;  // not the training seed
  std::vector<double> errors;
  long allocations = 0;
  int updates = 0, stroke_now = -1;
  cv::Mat mask;
  int racket_pixels = 0;
  rt::RecordRacketStrokes(o, [&](const rt::RecordedFrame& f) {
    if (f.stroke != stroke_now) {
      for (auto& t : trackers) t.Reset();
      stroke_now = f.stroke;
    }
    RacketCrfTracker& tr = trackers[f.camera];
    const bool warm = tr.has_frame();
    const long before = ttbot::test_support::Allocations();
    tr.Update(*f.image);
    racket_pixels += tr.RacketMask(&mask);
    if (warm) allocations += ttbot::test_support::Allocations() - before, ++updates;
    errors.push_back((tr.window_centre() - f.racket_px).norm());
  });
  ASSERT_GT(updates, 100);
  EXPECT_EQ(allocations, 0);
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2], p90 = sorted[sorted.size() * 9 / 10];
  std::printf("%zu frames: MAP window centre vs projected true racket centre: median %.2f px, p90 %.2f px, "
              "max %.2f px; %.1f racket pixels per window\n",
              errors.size(), median, p90, sorted.back(), double(racket_pixels) / errors.size());
  // The blade's image radius is ~11 px and the labels are snapped to the 4 px grid; the window
  // (a colour histogram) is pulled a little towards the hand and handle.
  EXPECT_LE(median, 6.0);
  EXPECT_LE(p90, 10.0);
  EXPECT_GT(double(racket_pixels) / errors.size(), 100.0);
}

// A model swapped in while tracking (rt/racket_perception.h): the same model continues its
// predecessor's chain exactly (identical marginal and window over later frames, no allocation);
// a model on another grid starts at the predecessor's window.
TEST(RacketCrfTracker, ContinueFromTakesOverThePredecessorsChain) {
  const RacketTrackerModel model = LoadRacketTrackerModel(DefaultRacketTrackerModelPath());
  RacketCrfTracker old_one(model, 640, 480), reference(model, 640, 480), same(model, 640, 480);
  RacketTrackerModel coarse = model;
  coarse.step_px = 8;
  coarse.max_displacement_px = 32;
  RacketCrfTracker other_grid(coarse, 640, 480);
  rt::RacketRecordingOptions o;
  o.strokes = 1;
  o.seed = 78;
  int frame = 0, compared = 0;
  long allocations = -1;
  double max_marginal_diff = 0, other_grid_centre_px = -1;
  rt::RecordRacketStrokes(o, [&](const rt::RecordedFrame& f) {
    if (f.camera != 0) return;
    ++frame;
    if (frame <= 20) {  // both follow the same frames; then `same` takes over old_one's chain
      old_one.Update(*f.image);
      reference.Update(*f.image);
      if (frame == 20) {
        const long before = ttbot::test_support::Allocations();
        same.ContinueFrom(old_one);
        allocations = ttbot::test_support::Allocations() - before;
        other_grid.ContinueFrom(old_one);
        other_grid_centre_px = (other_grid.window_centre() - old_one.window_centre()).norm();
      }
      return;
    }
    same.Update(*f.image);
    reference.Update(*f.image);
    ++compared;
    max_marginal_diff = std::max(max_marginal_diff, cv::norm(same.marginal(), reference.marginal(), cv::NORM_INF));
    EXPECT_EQ(same.window(), reference.window()) << "frame " << frame;
  });
  ASSERT_GT(compared, 10);
  EXPECT_EQ(max_marginal_diff, 0.0);
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(other_grid.has_frame());
  EXPECT_LE(other_grid_centre_px, 8.0);  // the nearest configuration of an 8 px grid
  RacketCrfTracker cold(model, 640, 480);
  cold.ContinueFrom(RacketCrfTracker(model, 640, 480));  // a predecessor without a frame
  EXPECT_FALSE(cold.has_frame());
}

TEST(RacketTrackerModel, FileRoundTripAndErrors) {
  const RacketTrackerModel m = TinyModel();
  const std::string path = ::testing::TempDir() + "/racket_model.yaml";
  SaveRacketTrackerModel(path, m);
  const RacketTrackerModel r = LoadRacketTrackerModel(path);
  ASSERT_EQ(r.palette.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(r.alpha[k], m.alpha[k]);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(r.palette[k][c], m.palette[k][c]);
  }
  EXPECT_EQ(r.beta, m.beta);
  EXPECT_EQ(r.window_px, m.window_px);

  auto write = [&](const std::string& text) {
    std::ofstream(path) << text;
    return path;
  };
  auto message = [&](const std::string& text) {
    try {
      LoadRacketTrackerModel(write(text));
    } catch (const common::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string pal = "palette: [[0, 1, 1], [120, 1, 1]]\n";
  EXPECT_NE(message(pal + "alpha: [1]\n").find("alpha"), std::string::npos);  // K mismatch names alpha
  EXPECT_NE(message(pal + "alpha: [1, 2]\nwindow_px: 30\n").find("window_px"), std::string::npos);
  EXPECT_NE(message(pal + "alpha: [1, 2]\nstep_px: 0\n").find("step_px"), std::string::npos);
  EXPECT_NE(message(pal + "alpha: [1, 2]\ngamma: 3\n").find("gamma: unknown key"), std::string::npos);
  EXPECT_NE(message(pal + "alpha: [1, 2]\n").find("no error"), std::string::npos);
  EXPECT_NE(message("palette: [[0, 2, 1]]\nalpha: [1]\n").find("palette[0]"), std::string::npos);
  EXPECT_NE(message("alpha: [1]\n").find(path), std::string::npos);  // names the file
  EXPECT_THROW(LoadRacketTrackerModel(::testing::TempDir() + "/missing.yaml"), common::ConfigError);
  EXPECT_THROW(RacketCrfTracker(m, 4, 4), std::invalid_argument);  // window larger than the image
}

}  // namespace
}  // namespace ttbot::perception
