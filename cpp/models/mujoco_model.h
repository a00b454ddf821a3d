#pragma once
// RAII owner of an mjModel compiled from MJCF text (MuJoCo 2.2.2 C API, loaded through its
// virtual file system so nothing touches the disk), plus name -> id lookups that fail loudly.
//
//   MujocoModel model(BuildDefaultSceneMjcf());
//   MujocoData data = model.MakeData();           // one mjData per simulation/scratch user
//   data->qpos[...] = ...; mj_kinematics(model.model(), data.get());
//   const int site = model.SiteId("racket_centre");

#include <memory>
#include <stdexcept>
#include <string>

#include <mujoco/mujoco.h>

namespace ttbot::models {

/// Thrown when the XML does not compile; what() holds MuJoCo's own error text.
class MujocoLoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MujocoData = std::unique_ptr<mjData, MjDataDeleter>;

class MujocoModel {
 public:
  /// Compiles `xml`; `name` is the virtual file name shown in MuJoCo's messages.
  explicit MujocoModel(const std::string& xml, const std::string& name = "scene.xml");
  ~MujocoModel();
  MujocoModel(MujocoModel&& other) noexcept;
  MujocoModel& operator=(MujocoModel&& other) noexcept;
  MujocoModel(const MujocoModel&) = delete;
  MujocoModel& operator=(const MujocoModel&) = delete;

  const mjModel* model() const { return model_; }
  /// For tests and tools that tweak options (e.g. the timestep) after loading.
  mjModel* mutable_model() { return model_; }

  /// A fresh mjData for this model (allocates; call outside loops).
  MujocoData MakeData() const;

  /// Ids by name; throw std::out_of_range naming the missing object.
  int BodyId(const std::string& name) const { return Id(mjOBJ_BODY, name, "body"); }
  int SiteId(const std::string& name) const { return Id(mjOBJ_SITE, name, "site"); }
  int JointId(const std::string& name) const { return Id(mjOBJ_JOINT, name, "joint"); }
  int ActuatorId(const std::string& name) const { return Id(mjOBJ_ACTUATOR, name, "actuator"); }
  int CameraId(const std::string& name) const { return Id(mjOBJ_CAMERA, name, "camera"); }

 private:
  int Id(int type, const std::string& name, const char* what) const;
  mjModel* model_ = nullptr;
};

}  // namespace ttbot::models
