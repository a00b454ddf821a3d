#include "models/mujoco_model.h"

#include <cstring>
#include <mutex>
#include <vector>

namespace ttbot::models {

namespace {

mjModel* Compile(const std::string& xml, const std::string& name) {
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
  mjModel* m = mj_loadXML(name.c_str(), vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!m) throw MujocoLoadError("MujocoModel: MuJoCo could not load '" + name + "': " + error);
  return m;
}

// The last few compiled models of this process, by (name, MJCF text). A process that builds the
// same loop again and again (the outcome episodes: thousands of short runs) copies a compiled
// model (mj_copyModel: the same model, bit for bit) instead of parsing and compiling the MJCF
// each time, which was ~10 % of an episode.
class CompiledModelCache {
 public:
  static constexpr std::size_t kEntries = 8;
  ~CompiledModelCache() {
    for (auto& e : entries_) mj_deleteModel(e.model);
  }
  mjModel* Get(const std::string& xml, const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& e : entries_)
      if (e.name == name && e.xml == xml) {
        mjModel* copy = mj_copyModel(nullptr, e.model);
        if (!copy) throw MujocoLoadError("MujocoModel: mj_copyModel failed for '" + name + "'");
        return copy;
      }
    mjModel* m = Compile(xml, name);
    mjModel* keep = mj_copyModel(nullptr, m);
    if (keep) {
      if (entries_.size() == kEntries) {
        mj_deleteModel(entries_.front().model);
        entries_.erase(entries_.begin());
      }
      entries_.push_back({name, xml, keep});
    }
    return m;
  }

 private:
  struct Entry {
    std::string name, xml;
    mjModel* model;
  };
  std::mutex mutex_;
  std::vector<Entry> entries_;
};

}  // namespace

MujocoModel::MujocoModel(const std::string& xml, const std::string& name) {
  static CompiledModelCache cache;
  model_ = cache.Get(xml, name);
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
