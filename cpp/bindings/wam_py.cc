// Python view of the WAM: DH kinematics, its config, the MJCF scene and a small MuJoCo arm
// driven by the inverse-dynamics controller (for tests and simulated sweeps). Documentation of
// each function lives in the C++ headers named below. Configs cross as YAML text merged over
// the defaults (one field list: the Serialize visitors), and come back as dicts.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include "bindings/py_archive.h"
#include <pybind11/stl.h>

#include <optional>
#include <vector>

#include "common/yaml_archive.h"
#include "control/inverse_dynamics_controller.h"  // InverseDynamicsController, ControllerConfig
#include "kinematics/wam_dh.h"                    // WamForwardKinematics, WamToolJacobian
#include "models/mujoco_model.h"                   // MujocoModel
#include "sim/world/scene_mjcf.h"                     // BuildSceneMjcf

namespace py = pybind11;

namespace ttbot::bindings {
namespace {

using kinematics::JointVector;
using Matrix4 = Eigen::Matrix4d;


template <typename T> T FromYaml(const std::string& yaml, const char* what) {
  T value;
  if (!yaml.empty()) common::LoadYamlString(yaml, what, &value);
  return value;
}

Eigen::Isometry3d ToIsometry(const std::optional<Matrix4>& m) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  if (m) t.matrix() = *m;
  return t;
}

// A scene loaded in MuJoCo, with the controller, for tests: set q, read frames, run closed loop.
class MujocoArm {
 public:
  MujocoArm(const std::string& xml, const std::string& controller_yaml)
      : model_(xml.empty() ? sim::BuildDefaultSceneMjcf() : xml),
        data_(model_.MakeData()),
        controller_(model_, FromYaml<control::ControllerConfig>(controller_yaml, "controller")) {}

  void SetQ(const JointVector& q, const std::optional<JointVector>& qd) {
    for (int i = 0; i < 7; ++i) data_->qpos[i] = q[i], data_->qvel[i] = qd ? (*qd)[i] : 0.0;
    mj_kinematics(model_.model(), data_.get());
  }
  JointVector Q() const { return JointVector(data_->qpos); }
  JointVector Qd() const { return JointVector(data_->qvel); }

  Matrix4 BodyPose(const std::string& name) const {
    const int id = model_.BodyId(name);
    return Pose(data_->xpos + 3 * id, data_->xmat + 9 * id);
  }
  Matrix4 SitePose(const std::string& name) const {
    const int id = model_.SiteId(name);
    return Pose(data_->site_xpos + 3 * id, data_->site_xmat + 9 * id);
  }
  double BodyMass(const std::string& name) const { return model_.model()->body_mass[model_.BodyId(name)]; }

  // n_ticks control ticks, each holding the torque for steps_per_tick physics steps.
  py::dict StepControlled(const JointVector& q_des, const JointVector& qd_des, const JointVector& qdd_des, int n_ticks,
                          int steps_per_tick) {
    if (n_ticks < 0 || steps_per_tick < 1) throw std::invalid_argument("n_ticks >= 0 and steps_per_tick >= 1 required");
    Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor> qs(n_ticks, 7), taus(n_ticks, 7);
    Eigen::Matrix<bool, Eigen::Dynamic, 7, Eigen::RowMajor> sat(n_ticks, 7);
    {
      py::gil_scoped_release release;
      for (int k = 0; k < n_ticks; ++k) {
        const control::ControllerOutput& out = controller_.Compute(Q(), Qd(), q_des, qd_des, qdd_des);
        for (int i = 0; i < 7; ++i) data_->ctrl[i] = out.torque[i], sat(k, i) = out.saturated[i];
        taus.row(k) = out.torque.transpose();
        for (int s = 0; s < steps_per_tick; ++s) mj_step(model_.model(), data_.get());
        qs.row(k) = Q().transpose();
      }
    }
    py::dict r;
    r["q"] = qs;
    r["torque"] = taus;
    r["saturated"] = sat;
    return r;
  }

  double timestep() const { return model_.model()->opt.timestep; }

 private:
  static Matrix4 Pose(const mjtNum* pos, const mjtNum* mat) {
    Matrix4 t = Matrix4::Identity();
    for (int r = 0; r < 3; ++r) {
      t(r, 3) = pos[r];
      for (int c = 0; c < 3; ++c) t(r, c) = mat[3 * r + c];
    }
    return t;
  }
  models::MujocoModel model_;
  models::MujocoData data_;
  control::InverseDynamicsController controller_;
};

}  // namespace

void InitWam(py::module_& m) {
  m.def(
      "wam_forward_kinematics",
      [](const JointVector& q, const std::optional<Matrix4>& base, const std::optional<Matrix4>& tool) {
        const auto f = kinematics::WamForwardKinematics(q, ToIsometry(base), ToIsometry(tool));
        std::vector<Matrix4> out;
        for (const auto& t : f.frame) out.push_back(t.matrix());
        out.push_back(f.tool.matrix());
        return out;
      },
      py::arg("q"), py::arg("base") = py::none(), py::arg("tool") = py::none(),
      "World poses (4x4) of DH frames 0..7 (0 = base, 7 = flange) followed by the tool frame; see kinematics/wam_dh.h.");
  m.def(
      "wam_tool_jacobian",
      [](const JointVector& q, const std::optional<Matrix4>& base, const std::optional<Matrix4>& tool) {
        return kinematics::WamJacobianMatrix(kinematics::WamToolJacobian(q, ToIsometry(base), ToIsometry(tool)));
      },
      py::arg("q"), py::arg("base") = py::none(), py::arg("tool") = py::none(),
      "Geometric Jacobian (6x7, rows v then omega, world frame) of the tool frame's origin.");
  m.def("wam_config_defaults", [] { return ToPyDict(models::WamConfig{}); }, "WamConfig defaults as a dict.");
  m.def(
      "wam_config_base_and_tool",
      [](const std::string& wam_yaml) {
        const auto c = FromYaml<models::WamConfig>(wam_yaml, "wam");
        return std::make_pair(Matrix4(c.base().matrix()), Matrix4(c.tool().matrix()));
      },
      py::arg("wam_yaml") = "", "(world_T_base, flange_T_racket) of a WamConfig (YAML over defaults).");
  m.def("camera_rig_defaults", [] { return ToPyDict(sim::CameraRig{}); }, "CameraRig defaults as a dict.");
  m.def("controller_config_defaults", [] { return ToPyDict(control::ControllerConfig{}); },
        "ControllerConfig defaults as a dict.");
  m.def(
      "build_scene_mjcf",
      [](const std::string& table_yaml, const std::string& racket_yaml, const std::string& wam_yaml,
         const std::string& cameras_yaml, double timestep) {
        return sim::BuildSceneMjcf(FromYaml<models::TableConfig>(table_yaml, "table"),
                                     FromYaml<models::RacketGeometry>(racket_yaml, "racket"),
                                     FromYaml<models::WamConfig>(wam_yaml, "wam"),
                                     FromYaml<sim::CameraRig>(cameras_yaml, "cameras"), timestep);
      },
      py::arg("table_yaml") = "", py::arg("racket_yaml") = "", py::arg("wam_yaml") = "", py::arg("cameras_yaml") = "",
      py::arg("timestep") = 0.001, "MJCF text of the scene (world/scene_mjcf.h); configs as YAML over the defaults.");

  py::class_<MujocoArm>(m, "MujocoArm", "The scene in MuJoCo with the inverse-dynamics controller (tests, sweeps).")
      .def(py::init<const std::string&, const std::string&>(), py::arg("xml") = "", py::arg("controller_yaml") = "")
      .def("set_q", &MujocoArm::SetQ, py::arg("q"), py::arg("qd") = py::none(), "Set the state and run mj_kinematics.")
      .def_property_readonly("q", &MujocoArm::Q)
      .def_property_readonly("qd", &MujocoArm::Qd)
      .def_property_readonly("timestep", &MujocoArm::timestep)
      .def("body_pose", &MujocoArm::BodyPose, py::arg("name"), "World pose (4x4) of a body.")
      .def("site_pose", &MujocoArm::SitePose, py::arg("name"), "World pose (4x4) of a site.")
      .def("body_mass", &MujocoArm::BodyMass, py::arg("name"))
      .def("step_controlled", &MujocoArm::StepControlled, py::arg("q_des"), py::arg("qd_des"), py::arg("qdd_des"),
           py::arg("n_ticks"), py::arg("steps_per_tick") = 2,
           "Closed loop: per tick, controller torque held for steps_per_tick mj_step calls. Returns dict of "
           "q (n,7) after each tick, torque (n,7), saturated (n,7).");
}

}  // namespace ttbot::bindings
