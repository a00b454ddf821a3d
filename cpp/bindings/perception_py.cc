// Python view of ball state estimation (cpp/perception/ball_filter.h; the documentation lives
// there). BallFilterConfig crosses as a dict or YAML text merged over the defaults with the
// loader's checks (one field list: its Serialize visitor) and comes back as a dict.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <string>

#include <pybind11/numpy.h>

#include <memory>

#include "bindings/py_archive.h"
#include "common/random.h"
#include "perception/ball_filter.h"
#include "perception/calibration_io.h"
#include "perception/color_palette.h"
#include "perception/racket_crf_learning.h"
#include "perception/racket_crf_tracker.h"
#include "perception/racket_tracker_model.h"
#include "rt/racket_stroke_recorder.h"
#include "sim/world/camera_rig.h"

namespace py = pybind11;

namespace ttbot::bindings {
namespace {

using perception::BallEstimate;
using perception::BallFilter;
using perception::BallFilterConfig;

py::dict EstimateDict(const BallEstimate& e) {
  py::dict d;
  d["t"] = e.t;
  d["pos"] = e.pos;
  d["vel"] = e.vel;
  d["cov"] = e.cov;
  d["spin"] = e.spin;
  d["spin_cov"] = e.spin_cov;
  d["spin_pv_cov"] = e.spin_pv_cov;
  return d;
}

using perception::RacketCrfTrainingSet;

std::vector<std::array<double, 3>> Centres(const py::array_t<double, py::array::c_style | py::array::forcecast>& c) {
  if (c.ndim() != 2 || c.shape(1) != 3) throw std::invalid_argument("centres: expected an array of shape (K, 3)");
  std::vector<std::array<double, 3>> out(c.shape(0));
  for (py::ssize_t k = 0; k < c.shape(0); ++k) out[k] = {c.at(k, 0), c.at(k, 1), c.at(k, 2)};
  return out;
}

py::array_t<uint8_t> ImageArray(const cv::Mat& bgr) {
  py::array_t<uint8_t> a({bgr.rows, bgr.cols, 3});
  for (int y = 0; y < bgr.rows; ++y) std::memcpy(a.mutable_data(y), bgr.ptr<uint8_t>(y), 3 * bgr.cols);
  return a;
}

void InitRacketTracking(py::module_& m) {
  py::class_<RacketCrfTrainingSet>(m, "RacketTrainingSet",
                                   "Labelled opponent-camera sequences and the CRF likelihood (racket_crf_learning.h)")
      .def_property_readonly("frames", &RacketCrfTrainingSet::frames)
      .def_property_readonly("n_sequences", [](const RacketCrfTrainingSet& s) { return s.sequences().size(); })
      .def_property_readonly("bins", &RacketCrfTrainingSet::bins)
      .def("sequence_info", [](const RacketCrfTrainingSet& s) {
             py::list out;
             for (const auto& q : s.sequences())
               out.append(py::dict(py::arg("camera") = q.camera, py::arg("frames") = q.colour.size(),
                                   py::arg("roi") = py::make_tuple(q.roi.x, q.roi.y, q.roi.width, q.roi.height)));
             return out;
           }, "camera, frames and crop (x, y, w, h) of every sequence")
      .def("sample_hsv", [](const RacketCrfTrainingSet& s, int n, uint64_t seed) {
             // Uniform over the stored pixels: sequence by frame count, then frame, then pixel.
             common::Rng rng(seed);
             const int frames = s.frames();
             if (frames == 0 || n < 1) throw std::invalid_argument("sample_hsv: no frames or n < 1");
             py::array_t<double> out({n, 3});
             for (int i = 0; i < n; ++i) {
               int f = static_cast<int>(rng.Uniform01() * frames);
               const perception::RacketCrfSequence* q = nullptr;
               for (const auto& seq : s.sequences()) {
                 if (f < static_cast<int>(seq.colour.size())) { q = &seq; break; }
                 f -= static_cast<int>(seq.colour.size());
               }
               const cv::Mat& img = q->colour[f];
               const int x = static_cast<int>(rng.Uniform01() * img.cols), y = static_cast<int>(rng.Uniform01() * img.rows);
               const int c = img.at<uint16_t>(y, x) & 0x7fff;
               const int half = 1 << (7 - perception::ColorPalette::kBits), sh = 8 - perception::ColorPalette::kBits;
               const int mask = (1 << perception::ColorPalette::kBits) - 1;
               const Eigen::Vector3d hsv = perception::ColorPalette::BgrToHsv(
                   ((c >> (2 * perception::ColorPalette::kBits)) << sh) + half,
                   (((c >> perception::ColorPalette::kBits) & mask) << sh) + half, ((c & mask) << sh) + half);
               out.mutable_at(i, 0) = hsv[0], out.mutable_at(i, 1) = hsv[1], out.mutable_at(i, 2) = hsv[2];
             }
             return out;
           }, py::arg("n"), py::arg("seed") = 1,
           "n random stored pixels as HSV (h [deg], s, v), each at its colour-table cell's centre colour")
      .def("set_palette", [](RacketCrfTrainingSet& s, const py::array_t<double, py::array::c_style | py::array::forcecast>& c) {
             const perception::ColorPalette p(Centres(c));
             py::gil_scoped_release release;
             s.SetPalette(p);
           }, py::arg("centres"), "Maps every stored pixel to its bin of the palette (K, 3) of HSV centres")
      .def("log_likelihood", [](const RacketCrfTrainingSet& s, const std::vector<double>& alpha,
                                const std::array<double, 2>& beta, bool gradient) {
             std::vector<double> ga;
             std::array<double, 2> gb{};
             double ll;
             {
               py::gil_scoped_release release;
               ll = s.LogLikelihood(alpha, beta, gradient ? &ga : nullptr, gradient ? &gb : nullptr);
             }
             return py::make_tuple(ll, py::array_t<double>(ga.size(), ga.data()), py::array_t<double>(2, gb.data()));
           }, py::arg("alpha"), py::arg("beta"), py::arg("gradient") = true,
           "(log-likelihood, d/d alpha (K), d/d beta (2)) summed over the sequences (forward-backward)")
      .def("face_counts", &RacketCrfTrainingSet::FaceCounts,
           "K x 2: pixels of each bin in the labelled windows on the true rubber face, and off it");

  m.def("record_racket_training_set",
        [](int strokes, uint64_t seed, const std::string& player, int window_px, int step_px, int max_disp_px,
           const py::object& image) {
          rt::RacketRecordingOptions o;
          o.strokes = strokes;
          o.seed = seed;
          o.player = player;
          o.image = ConfigFromPy<sim::OpponentImageConfig>(image, "image");
          int cuts = 0;
          std::unique_ptr<RacketCrfTrainingSet> set;
          {
            py::gil_scoped_release release;
            set = std::make_unique<RacketCrfTrainingSet>(
                rt::RecordRacketTrainingSet(o, window_px, step_px, max_disp_px, &cuts));
          }
          return py::make_tuple(std::move(set), cuts);
        },
        py::arg("strokes") = 10, py::arg("seed") = 1, py::arg("player") = "A", py::arg("window_px") = 32,
        py::arg("step_px") = 4, py::arg("max_displacement_px") = 32, py::arg("image") = py::none(),
        "Plays `strokes` strokes of the simulated opponent, renders the opponent cameras and returns\n"
        "(RacketTrainingSet, cuts): labelled sequences per camera and stroke (imaging/racket_stroke_recorder.h).");
  m.def("opponent_camera_frames",
        [](int strokes, uint64_t seed, int stride) {
          rt::RacketRecordingOptions o;
          o.strokes = strokes;
          o.seed = seed;
          py::list out;
          int k = 0;
          rt::RecordRacketStrokes(o, [&](const rt::RecordedFrame& f) {
            if (k++ % stride) return;
            out.append(py::dict(py::arg("camera") = f.camera, py::arg("t") = f.t, py::arg("image") = ImageArray(*f.image),
                                py::arg("racket_px") = f.racket_px, py::arg("red_face") = f.renderer->last_face_red()));
          });
          return out;
        },
        py::arg("strokes") = 1, py::arg("seed") = 1, py::arg("stride") = 10,
        "Every stride-th rendered opponent-camera frame of `strokes` strokes: {camera, t, image (BGR), racket_px, red_face}");
  m.def("palette_bins", [](const py::array_t<double, py::array::c_style | py::array::forcecast>& centres,
                           const py::array_t<uint8_t, py::array::c_style | py::array::forcecast>& bgr) {
          const perception::ColorPalette p(Centres(centres));
          if (bgr.ndim() != 2 || bgr.shape(1) != 3) throw std::invalid_argument("bgr: expected shape (N, 3)");
          py::array_t<int> out(bgr.shape(0));
          for (py::ssize_t i = 0; i < bgr.shape(0); ++i) out.mutable_at(i) = p.Bin(bgr.at(i, 0), bgr.at(i, 1), bgr.at(i, 2));
          return out;
        }, py::arg("centres"), py::arg("bgr"), "Bin (colour-table lookup, as the tracker does) of each BGR colour");
  m.def("save_racket_tracker_model", [](const std::string& path, const py::object& model) {
          perception::SaveRacketTrackerModel(path, ConfigFromPy<perception::RacketTrackerModel>(model, path.c_str()));
        }, py::arg("path"), py::arg("model"), "Writes a model (dict of racket_tracker_model.h's fields) as YAML");
  m.def("load_racket_tracker_model", [](const std::string& path) {
          return ToPyDict(perception::LoadRacketTrackerModel(path));
        }, py::arg("path"), "The model file as a dict; ConfigError names the file and key");
  py::class_<perception::RacketCrfTracker>(m, "RacketCrfTracker", "Per-camera racket CRF filter (racket_crf_tracker.h)")
      .def(py::init([](const std::string& path, int width, int height) {
             return perception::RacketCrfTracker(perception::LoadRacketTrackerModel(path), width, height);
           }), py::arg("model_path"), py::arg("width") = 640, py::arg("height") = 480)
      .def("update", [](perception::RacketCrfTracker& t, const py::array_t<uint8_t, py::array::c_style>& bgr) {
             if (bgr.ndim() != 3 || bgr.shape(2) != 3) throw std::invalid_argument("bgr: expected (H, W, 3) uint8");
             const cv::Mat img(static_cast<int>(bgr.shape(0)), static_cast<int>(bgr.shape(1)), CV_8UC3,
                               const_cast<uint8_t*>(bgr.data()));
             t.Update(img);
           }, py::arg("bgr"))
      .def("reset", &perception::RacketCrfTracker::Reset)
      .def_property_readonly("window", [](const perception::RacketCrfTracker& t) {
             const cv::Rect r = t.window();
             return py::make_tuple(r.x, r.y, r.width, r.height);
           })
      .def_property_readonly("window_centre", &perception::RacketCrfTracker::window_centre)
      .def_property_readonly("confidence", &perception::RacketCrfTracker::confidence)
      .def_property_readonly("marginal", [](const perception::RacketCrfTracker& t) {
             const cv::Mat& m = t.marginal();
             py::array_t<double> a({m.rows, m.cols});
             std::memcpy(a.mutable_data(), m.ptr<double>(), sizeof(double) * m.total());
             return a;
           })
      .def_property_readonly("racket_mask", [](const perception::RacketCrfTracker& t) {
             cv::Mat m;
             t.RacketMask(&m);
             py::array_t<uint8_t> a({m.rows, m.cols});
             for (int y = 0; y < m.rows; ++y) std::memcpy(a.mutable_data(y), m.ptr<uint8_t>(y), m.cols);
             return a;
           }, "Racket pixels inside window (255, else 0): what the 3-D part takes from this camera.")
      .def_property_readonly("unary", [](const perception::RacketCrfTracker& t) {
             const cv::Mat& m = t.unary();
             py::array_t<double> a({m.rows, m.cols});
             std::memcpy(a.mutable_data(), m.ptr<double>(), sizeof(double) * m.total());
             return a;
           });
  m.def("default_racket_tracker_model_path", &perception::DefaultRacketTrackerModelPath);
}

}  // namespace

void InitPerception(py::module_& m) {
  InitRacketTracking(m);
  m.def(
      "write_rig_calibrations",
      [](const std::string& dir, const py::object& rig) {
        const auto r = ConfigFromPy<sim::CameraRig>(rig, "cameras");
        auto paths = perception::WriteRigCalibrations(dir, r.ball_cameras);
        for (auto& p : perception::WriteRigCalibrations(dir, r.opponent_cameras)) paths.push_back(p);
        return paths;
      },
      py::arg("dir"), py::arg("rig") = py::none(),
      "Writes <dir>/<camera>.yaml (OpenCV FileStorage) for every camera of the rig (default: the\n"
      "world's cameras); returns the paths.");
  m.def(
      "read_calibration",
      [](const std::string& path) {
        std::string name;
        const perception::CameraModel c = perception::ReadCalibration(path, &name);
        py::dict d;
        d["camera_name"] = name;
        d["image_size"] = py::make_tuple(c.width, c.height);
        d["fx"] = c.fx, d["fy"] = c.fy, d["cx"] = c.cx, d["cy"] = c.cy;
        d["distortion"] = c.distortion;
        d["R"] = c.R;
        d["t"] = c.t;
        d["center"] = c.Center();
        return d;
      },
      py::arg("path"), "One calibration file (OpenCV FileStorage YAML) as a dict; RuntimeError names the file and key.");
  m.def(
      "project_points",
      [](const py::object& camera, const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& points) {
        const perception::CameraModel c =
            perception::CameraModel::FromConfig(ConfigFromPy<models::CameraConfig>(camera, "camera"));
        Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> px(points.rows(), 2);
        Eigen::Array<bool, Eigen::Dynamic, 1> ok(points.rows());
        for (Eigen::Index i = 0; i < points.rows(); ++i) {
          Eigen::Vector2d p;
          ok[i] = c.Project(points.row(i).transpose(), &p);
          px.row(i) = p.transpose();
        }
        return py::make_tuple(px, ok);
      },
      py::arg("camera"), py::arg("points"),
      "Pixels of world points (N x 3) in a rig camera (a world.cameras entry as a dict): (N x 2, ok[N]),\n"
      "ok false behind the camera.");
  m.def("ball_filter_config_defaults", [] { return ToPyDict(BallFilterConfig{}); },
        "BallFilterConfig defaults as a dict.");
  m.def("ball_filter_config_fields", [] { return FieldDocs(BallFilterConfig{}); },
        "Dotted key -> (description, lower bound, upper bound, allowed strings) of BallFilterConfig.");

  py::class_<BallFilter>(m, "BallFilter", "Ball EKF on the drag model / quadratic-fit estimator (ball_filter.h)")
      .def(py::init([](const py::object& config) { return BallFilter(ConfigFromPy<BallFilterConfig>(config, "ball_filter")); }),
           py::arg("config") = py::none(), "config: None (defaults), a dict or YAML text merged over the defaults")
      .def("config", [](const BallFilter& f) { return ToPyDict(f.config()); })
      .def("update", [](BallFilter& f, double t, const Eigen::Vector3d& z) {
             return std::string(perception::OutcomeName(f.Update(t, z)));
           }, py::arg("t"), py::arg("z"),
           "Processes the measured ball centre z [m] at t [s]; returns the outcome: 'ignored', 'init_point',\n"
           "'initialised', 'accepted', 'rejected' or 'new_flight'.")
      .def("predict", [](const BallFilter& f, double t) -> py::object {
             BallEstimate e;
             return f.Predict(t, &e) ? py::object(EstimateDict(e)) : py::none();
           }, py::arg("t"), "{t, pos, vel, cov (6x6 of p, v), spin, spin_cov (3x3), spin_pv_cov (3x6: Cov(w, (p, v)))}\n"
           "propagated to t, or None without a track; the spin entries are zeros when not estimated.")
      .def("reset", &BallFilter::Reset, py::arg("t"), "Drops the track; measurements before t are ignored.")
      .def_property_readonly("status", [](const BallFilter& f) { return std::string(perception::StatusName(f.status())); })
      .def_property_readonly("estimate", [](const BallFilter& f) { return EstimateDict(f.estimate()); })
      .def_property_readonly("rejected", &BallFilter::rejected)
      .def_property_readonly("new_flights", &BallFilter::new_flights)
      .def_property_readonly("bounces", &BallFilter::bounces)
      .def_property_readonly("ignored", &BallFilter::ignored);
}

}  // namespace ttbot::bindings
