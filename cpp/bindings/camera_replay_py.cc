// ttbot._core.CameraReplay: one simulated camera's image of a logged instant, rendered by the
// same C++ renderers as the run (sim/imaging/ball_camera_renderer.h, opponent_camera_renderer.h),
// for `ttbot replay --view ball-camera:N|opponent-camera:N`.
//
// The scene comes from the log's truth (ball, opponent racket); the opponent's body is posed from
// the racket as in the run (PoseOpponentFigure). Sensor noise is re-drawn (the seed is the
// replay's), and the replayed camera never drops a frame nor dies: whether the run's camera
// delivered a frame is the log's to say (TT_BALL_DETECTIONS), not the renderer's.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "common/yaml_archive.h"
#include "perception/camera_model.h"
#include "rt/system_config.h"
#include "sim/imaging/ball_camera_renderer.h"
#include "sim/imaging/opponent_camera_renderer.h"
#include "sim/imaging/opponent_figure.h"

namespace py = pybind11;

namespace ttbot::bindings {
namespace {

using Vec = py::array_t<double, py::array::c_style | py::array::forcecast>;

Eigen::Vector3d Vector3(const Vec& a, const char* what) {
  if (a.size() != 3) throw std::invalid_argument(std::string("CameraReplay.render: ") + what + " must have 3 values");
  return {a.at(0), a.at(1), a.at(2)};
}

class CameraReplay {
 public:
  CameraReplay(const std::string& config_path, const std::string& kind, int index, uint64_t seed) {
    rt::SystemConfig c;
    if (!config_path.empty()) common::LoadYamlFile(config_path, &c);
    const auto& w = c.world;
    racket_ = w.racket;
    figure_config_ = c.perception.racket.figure;
    if (kind == "ball") {
      if (index < 0 || index >= static_cast<int>(w.cameras.ball_cameras.size()))
        throw std::invalid_argument("CameraReplay: no ball camera " + std::to_string(index));
      sim::BallImageConfig ic = c.perception.images;
      ic.frame_drop_probability = 0.0;
      ic.dead_after_s = -1.0;
      camera_ = perception::CameraModel::FromConfig(w.cameras.ball_cameras[index]);
      ball_ = std::make_unique<sim::BallCameraRenderer>(*camera_, w.table, w.ball.nominal.radius, ic, seed);
    } else if (kind == "opponent") {
      if (index < 0 || index >= static_cast<int>(w.cameras.opponent_cameras.size()))
        throw std::invalid_argument("CameraReplay: no opponent camera " + std::to_string(index));
      sim::OpponentImageConfig ic = c.perception.racket.images;
      ic.drop_probability = 0.0;
      ic.dead_after_s = 1e9;
      camera_ = perception::CameraModel::FromConfig(w.cameras.opponent_cameras[index]);
      opponent_ = std::make_unique<sim::OpponentCameraRenderer>(*camera_, w.table, w.racket, ic, seed);
    } else {
      throw std::invalid_argument("CameraReplay: kind must be 'ball' or 'opponent', not '" + kind + "'");
    }
  }

  py::array_t<uint8_t> Render(double t, const std::optional<Vec>& ball_pos, const std::optional<Vec>& ball_vel,
                              const std::optional<Vec>& racket_center, const std::optional<Vec>& racket_normal,
                              const std::optional<Vec>& racket_velocity) {
    sim::RacketState racket;
    const bool has_racket = racket_center && racket_normal;
    if (has_racket) {
      racket.center = Vector3(*racket_center, "racket_center");
      racket.normal = Vector3(*racket_normal, "racket_normal").normalized();
      racket.orientation = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), racket.normal);
      if (racket_velocity) racket.velocity = Vector3(*racket_velocity, "racket_velocity");
    } else {
      racket.center = Eigen::Vector3d(0, 0, -5);  // out of sight
    }
    const Eigen::Vector3d p = ball_pos ? Vector3(*ball_pos, "ball_pos") : Eigen::Vector3d(0, 0, -5);
    const Eigen::Vector3d v = ball_vel ? Vector3(*ball_vel, "ball_vel") : Eigen::Vector3d::Zero();
    const sim::OpponentFigure figure = sim::PoseOpponentFigure(racket, racket_, figure_config_);
    const cv::Mat* image = nullptr;
    bool ok;
    {
      py::gil_scoped_release release;
      if (ball_)
        ok = ball_->Render(t, p, v, ball_pos.has_value(), has_racket ? &figure : nullptr, has_racket ? &racket : nullptr,
                           &image);
      else
        ok = opponent_->Render(t, racket, figure, ball_pos ? &p : nullptr, &image);
    }
    if (!ok || image == nullptr) throw std::runtime_error("CameraReplay: the renderer delivered no frame");
    py::array_t<uint8_t> a({image->rows, image->cols, 3});
    for (int y = 0; y < image->rows; ++y) std::memcpy(a.mutable_data(y), image->ptr<uint8_t>(y), 3 * image->cols);
    return a;
  }

  /// Pixel (u, v) of a world point through the camera's model (lens distortion included), or None
  /// behind the camera.
  std::optional<std::pair<double, double>> Project(const Vec& point) const {
    Eigen::Vector2d uv;
    if (!camera_->Project(Vector3(point, "point"), &uv)) return std::nullopt;
    return std::make_pair(uv.x(), uv.y());
  }

  int width() const { return camera_->width; }
  int height() const { return camera_->height; }

 private:
  std::optional<perception::CameraModel> camera_;
  models::RacketGeometry racket_;
  sim::OpponentFigureConfig figure_config_;
  std::unique_ptr<sim::BallCameraRenderer> ball_;
  std::unique_ptr<sim::OpponentCameraRenderer> opponent_;
};

}  // namespace

void InitCameraReplay(py::module_& m) {
  py::class_<CameraReplay>(m, "CameraReplay",
                           "One simulated camera of a config, rendering logged instants (ttbot replay's camera views).")
      .def(py::init<const std::string&, const std::string&, int, uint64_t>(), py::arg("config_path"), py::arg("kind"),
           py::arg("index"), py::arg("seed") = 1, "kind 'ball' or 'opponent'; config_path '' for the defaults.")
      .def("render", &CameraReplay::Render, py::arg("t"), py::arg("ball_pos") = py::none(),
           py::arg("ball_vel") = py::none(), py::arg("racket_center") = py::none(), py::arg("racket_normal") = py::none(),
           py::arg("racket_velocity") = py::none(),
           "BGR image (height, width, 3) at time t [s]; None ball or racket: not in the scene.")
      .def("project", &CameraReplay::Project, py::arg("point"), "(u, v) pixel of a world point, None behind the camera")
      .def_property_readonly("width", &CameraReplay::width)
      .def_property_readonly("height", &CameraReplay::height);
}

}  // namespace ttbot::bindings
