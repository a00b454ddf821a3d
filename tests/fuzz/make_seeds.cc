// The fuzz targets' seed corpora and the config target's dictionary, made at build time from the
// project's own encoders (so they follow the messages and the config structs as those change):
//
//   fuzz_make_seeds OUT_DIR SOURCE_DIR
//
// writes OUT_DIR/<target>/<name> (valid inputs: every message the robot decodes, each model kind
// small and large, the default config by sections, a calibration) and OUT_DIR/system_config.dict
// (every key of the config, for libFuzzer's -dict).

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <ttbot_msgs/control_command_t.hpp>
#include <ttbot_msgs/model_status_t.hpp>

#include "common/serialize.h"
#include "common/yaml_archive.h"
#include "fuzz_kinds.h"
#include "perception/calibration_io.h"
#include "perception/camera_model.h"
#include "perception/racket_tracker_model.h"
#include "rt/system_config.h"
#include "support/random_gp_model.h"
#include "support/random_policy_model.h"
#include "wire/channels.h"
#include "wire/gp_model_message.h"
#include "wire/message_auth.h"
#include "wire/policy_model_message.h"
#include "wire/racket_tracker_model_message.h"
#include "wire/striking_model_message.h"

namespace fs = std::filesystem;
using namespace ttbot;

namespace {

fs::path g_out;

void Write(const std::string& target, const std::string& name, const std::string& bytes) {
  fs::create_directories(g_out / target);
  std::ofstream(g_out / target / name, std::ios::binary) << bytes;
}
void Write(const std::string& target, const std::string& name, const std::vector<uint8_t>& bytes) {
  Write(target, name, std::string(bytes.begin(), bytes.end()));
}

// The index of the listener's kind (model_listener_fuzz.cc: first byte % number of kinds).
char ListenerPrefix(int8_t kind) {
  const std::vector<wire::ModelKind> kinds = fuzz::RobotModelKinds();
  for (std::size_t k = 0; k < kinds.size(); ++k)
    if (kinds[k].kind == kind) return static_cast<char>(k);
  throw std::logic_error("no such kind");
}

void Model(const std::string& target, int8_t kind, const std::string& name, const std::vector<uint8_t>& bytes) {
  Write(target, name, bytes);
  Write("model_listener", target + "_" + name, std::string(1, ListenerPrefix(kind)) + std::string(bytes.begin(), bytes.end()));
}

// Every key of a config struct, nested ones included (the dictionary).
struct KeyCollector {
  std::set<std::string>* keys;
  template <typename T>
  void Visit(const char* name, T* value, const char*, common::Limits = {}) {
    keys->insert(name);
    Into(value);
  }
  template <typename T>
  void Into(T* value) {
    if constexpr (common::IsSerializable<T>::value) {
      value->Serialize(this);
    } else if constexpr (common::IsStdVector<T>::value || common::IsStdArray<T>::value) {
      typename T::value_type e{};
      Into(&e);
    }
  }
};

// Each section and each sub-section of the config alone, at most kMaxConfigSeed bytes: the whole
// printed default (~30 kB) parses too slowly to fuzz fast.
constexpr std::size_t kMaxConfigSeed = 2048;
struct SectionWriter {
  std::string prefix;  // "world:\n" for a sub-section of world
  std::string name;
  template <typename T>
  void Visit(const char* field, T* value, const char*, common::Limits = {}) {
    if constexpr (common::IsSerializable<T>::value) {
      std::string text = std::string(field) + ":\n" + Indent(common::ToYaml(*value, false));
      if (!prefix.empty()) text = prefix + Indent(text);
      if (text.size() <= kMaxConfigSeed) Write("system_config", name + field, text);
      if (prefix.empty()) {
        SectionWriter sub{std::string(field) + ":\n", std::string(field) + "."};
        value->Serialize(&sub);
      }
    }
  }
  static std::string Indent(const std::string& text) {
    std::istringstream in(text);
    std::string line, out;
    while (std::getline(in, line)) out += "  " + line + "\n";
    return out;
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: fuzz_make_seeds OUT_DIR SOURCE_DIR\n");
    return 2;
  }
  g_out = argv[1];
  const fs::path source = argv[2];

  for (int8_t c : {ttbot_msgs::control_command_t::START, ttbot_msgs::control_command_t::STOP,
                   ttbot_msgs::control_command_t::SERVE, ttbot_msgs::control_command_t::SHUTDOWN, int8_t{99}}) {
    ttbot_msgs::control_command_t cmd{};
    cmd.utime = 1234567;
    cmd.command = c;
    Write("control_command", "command_" + std::to_string(c), wire::EncodeMessage(cmd));
    const std::vector<uint8_t> e = wire::EncodeMessage(cmd);
    Write("control_command", "signed_command_" + std::to_string(c),
          wire::SignMessage(fuzz::kAuthKey, wire::kControl, 1'000'000'000'000'000'000ull + c, e.data(), e.size()));
  }

  for (const auto& [name, n, inducing, blocks] :
       {std::tuple{"small", 6, 3, 2}, std::tuple{"larger", 24, 8, 3}}) {
    test_support::RandomGpOptions o;
    o.n = n;
    o.n_inducing = inducing;
    o.n_blocks = blocks;
    o.var_bins = n > 6 ? 3 : 0;  // the larger one has a variance calibration
    Model("gp_model", ttbot_msgs::model_status_t::KIND_GP, name,
          wire::EncodeGpModel(wire::GpModelMessage(test_support::RandomGpModel(o), 3, 1000)));
  }

  Model("policy_model", ttbot_msgs::model_status_t::KIND_POLICY, "random",
        wire::EncodePolicyModel(wire::PolicyModelMessage(test_support::RandomPolicyModel(4, 0.1), 3, 1000)));
  Model("policy_model", ttbot_msgs::model_status_t::KIND_POLICY, "timed",
        wire::EncodePolicyModel(wire::PolicyModelMessage(test_support::TimedPolicyModel(), 3, 1000)));

  const perception::RacketTrackerModel racket =
      perception::LoadRacketTrackerModel((source / "config" / "racket_tracker.yaml").string());
  Model("racket_tracker_model", ttbot_msgs::model_status_t::KIND_RACKET_TRACKER, "shipped",
        wire::EncodeMessage(wire::RacketTrackerModelMessage(racket, 3, 1000)));

  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int n : {0, 1, 7}) {
    wire::StrikingModel m;
    m.config.capacity = 10;
    for (int i = 0; i < n; ++i) m.entries.push_back({Eigen::Vector3d(u(rng) - 1.2, u(rng), 1.0 + 0.3 * u(rng)), u(rng)});
    Model("striking_model", ttbot_msgs::model_status_t::KIND_STRIKING, "entries_" + std::to_string(n),
          wire::EncodeStrikingModel(wire::StrikingModelMessage(m, 3, 1000)));
  }

  rt::SystemConfig config;
  SectionWriter sections;
  config.Serialize(&sections);
  // The config target's own flags (tests/fuzz/CMakeLists.txt and python/ttbot/fuzz.py pass them).
  std::ofstream(g_out / "system_config.flags")
      << "-dict=" << (g_out / "system_config.dict").string() << " -max_len=" << kMaxConfigSeed << "\n";
  Write("system_config", "empty", std::string());
  Write("system_config", "clock", std::string("executive:\n  clock: fast\n  duration_s: 2\nlcm:\n  url: \"memq://\"\n"));
  std::set<std::string> keys;
  KeyCollector collect{&keys};
  config.Serialize(&collect);
  std::ofstream dict(g_out / "system_config.dict");
  for (const std::string& k : keys) dict << "\"" << k << ":\"\n";

  // Calibrations as perception/calibration_io.h writes them: the default rig's cameras, one
  // with distortion.
  const fs::path tmp = g_out / "calibration.tmp.yaml";
  int i = 0;
  for (const auto& cam : config.world.cameras.ball_cameras) {
    perception::CameraModel c = perception::CameraModel::FromConfig(cam);
    if (i == 1) c.distortion = {-0.2, 0.05, 1e-3, -1e-3, 0.01};
    perception::WriteCalibration(tmp.string(), cam.name, c);
    std::ifstream in(tmp, std::ios::binary);
    Write("calibration", cam.name, std::string(std::istreambuf_iterator<char>(in), {}));
    if (++i == 2) break;
  }
  fs::remove(tmp);
  return 0;
}
