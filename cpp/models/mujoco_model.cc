#include "models/mujoco_model.h"

#include <cstring>

namespace ttbot::models {

MujocoModel::MujocoModel(const std::string& xml, const std::string& name) {
  // mjVFS holds fixed arrays of names (~2 MB): keep it off the stack.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const int rc = mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(xml.size()));
  if (rc != 0) {
    mj_deleteVFS(vfs.get());
    throw MujocoLoadError("MujocoModel: cannot create the virtual file '" + name + "' (code " + std::to_string(rc) + ")");
  }
  const int i = mj_findFileVFS(vfs.get(), name.c_str());
  std::memcpy(vfs->filedata[i], xml.data(), xml.size());
  char error[1024] = "";
  model_ = mj_loadXML(name.c_str(), vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!model_) throw MujocoLoadError("MujocoModel: MuJoCo could not load '" + name + "': " + error);
}

MujocoModel::~MujocoModel() {
  if (model_) mj_deleteModel(model_);
}

MujocoModel::MujocoModel(MujocoModel&& other) noexcept : model_(other.model_) { other.model_ = nullptr; }

MujocoModel& MujocoModel::operator=(MujocoModel&& other) noexcept {
  if (this != &other) {
    if (model_) mj_deleteModel(model_);
    model_ = other.model_;
    other.model_ = nullptr;
  }
  return *this;
}

MujocoData MujocoModel::MakeData() const {
  MujocoData d(mj_makeData(model_));
  if (!d) throw std::runtime_error("MujocoModel: mj_makeData failed");
  return d;
}

int MujocoModel::Id(int type, const std::string& name, const char* what) const {
  const int id = mj_name2id(model_, type, name.c_str());
  if (id < 0) throw std::out_of_range(std::string("MujocoModel: no ") + what + " named '" + name + "'");
  return id;
}

}  // namespace ttbot::models
