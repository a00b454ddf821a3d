// ttbot._core: the configuration of ttbot-rt and an in-process run of its loop.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <vector>

#include "bindings/py_archive.h"
#include "common/yaml_archive.h"
#include "rt/system.h"

namespace py = pybind11;

namespace ttbot::bindings {
namespace {

rt::SystemConfig LoadConfig(const std::string& path, const std::string& yaml_text) {
  rt::SystemConfig c;
  if (!path.empty()) common::LoadYamlFile(path, &c);
  if (!yaml_text.empty()) common::LoadYamlString(yaml_text, "<overrides>", &c);
  return c;
}

template <std::size_t N>
std::array<double, N> Array(const py::dict& d, const char* key) {
  if (!d.contains(key)) throw std::invalid_argument(std::string("episode: missing ") + key);
  const auto v = d[key].cast<std::vector<double>>();
  if (v.size() != N)
    throw std::invalid_argument(std::string("episode: ") + key + " has " + std::to_string(v.size()) +
                                " values, expected " + std::to_string(N));
  std::array<double, N> out;
  std::copy(v.begin(), v.end(), out.begin());
  return out;
}

Eigen::Vector3d Vec3(const py::dict& d, const char* key) {
  const auto a = Array<3>(d, key);
  return {a[0], a[1], a[2]};
}

// One episode of the dict form simulate_episodes documents.
rt::OutcomeEpisode EpisodeFromDict(const py::dict& d, int64_t* seed) {
  rt::OutcomeEpisode e;
  e.ball_t = d["ball_t"].cast<double>();
  e.ball.pos = Vec3(d, "pos");
  e.ball.vel = Vec3(d, "vel");
  e.ball.spin = Vec3(d, "spin");
  const auto c = Array<models::kBallCoefficientCount>(d, "coefficients");
  e.coefficients = models::BallCoefficientsFromArray(c.data());
  const std::string pose = d.contains("pose") && !d["pose"].is_none() ? d["pose"].cast<std::string>() : "";
  e.move = !pose.empty();
  if (e.move) {
    e.pose = decision::ParsePreparationPose(pose.c_str());
    e.move_t = d["move_t"].cast<double>();
  }
  if (d.contains("robot_racket_solid")) e.robot_racket_solid = d["robot_racket_solid"].cast<bool>();
  if (d.contains("fly_alone")) e.fly_alone = d["fly_alone"].cast<bool>();
  *seed = d["seed"].cast<int64_t>();
  return e;
}

py::dict ResultToDict(const rt::OutcomeEpisodeResult& r) {
  py::dict d;
  d["judged"] = r.judged;
  d["hit"] = r.outcome.hit;
  d["over_net"] = r.outcome.over_net;
  d["returned"] = r.outcome.returned;
  d["reward"] = r.outcome.reward;
  d["landed"] = r.outcome.landed;
  d["landing"] = std::vector<double>{r.outcome.landing.x(), r.outcome.landing.y()};
  d["min_distance"] = r.outcome.min_distance;
  d["refused"] = r.refused;
  d["end_t"] = r.end_t;
  d["max_torque_ratio"] = r.max_torque_ratio;
  d["crossed"] = r.crossed;
  d["cross_t"] = r.cross_t;
  d["cross_pos"] = std::vector<double>{r.cross_pos.x(), r.cross_pos.y(), r.cross_pos.z()};
  return d;
}

}  // namespace

void InitRt(py::module_& m) {
  m.def("default_config", [] { return ToPyDict(rt::SystemConfig{}); },
        "The built-in defaults of ttbot-rt's configuration, as a nested dict.");
  m.def("load_config", [](const std::string& path, const std::string& overrides) {
        return ToPyDict(LoadConfig(path, overrides)); },
        py::arg("path") = "", py::arg("overrides") = "",
        "Loads a YAML file (and YAML override text) over the defaults, with every check of ttbot-rt;\n"
        "raises ConfigError naming the file and key. Returns the nested dict.");
  m.def("config_yaml", [](const std::string& path, const std::string& overrides) {
        return common::ToYaml(LoadConfig(path, overrides)); },
        py::arg("path") = "", py::arg("overrides") = "",
        "The merged configuration as commented YAML (what `ttbot config show` prints).");
  m.def("config_fields", [] { return FieldDocs(rt::SystemConfig{}); },
        "Dotted key -> (description, lower bound, upper bound, allowed strings) for every field.");
  m.def(
      "run_system",
      [](const std::string& path, const std::string& overrides, const std::string& log_path) {
        const rt::SystemConfig config = LoadConfig(path, overrides);
        if (!(config.executive.duration_s > 0))
          throw std::invalid_argument("run_system: executive.duration_s must be > 0 (it would never return)");
        py::gil_scoped_release release;
        rt::RunOptions options;
        options.log_path = log_path;
        rt::System system(config, options);
        system.Run(nullptr);
        return system.SummaryJson();
      },
      py::arg("path") = "", py::arg("overrides") = "", py::arg("log_path") = "",
      "Runs ttbot-rt's loop in this process (same code as the binary) for executive.duration_s,\n"
      "which must be > 0; returns the summary JSON text.");
  m.def(
      "simulate_episodes",
      [](const std::string& path, const std::string& overrides, const py::list& episodes, const std::string& log_dir) {
        rt::SystemConfig config = LoadConfig(path, overrides);
        if (config.executive.clock != rt::ClockMode::kFast)
          throw std::invalid_argument("simulate_episodes: executive.clock must be fast");
        if (!(config.executive.duration_s > 0))
          throw std::invalid_argument("simulate_episodes: executive.duration_s (the longest episode) must be > 0");
        std::vector<rt::OutcomeEpisode> cases;
        std::vector<int64_t> seeds;
        for (const auto& item : episodes) {
          int64_t seed = 0;
          cases.push_back(EpisodeFromDict(item.cast<py::dict>(), &seed));
          seeds.push_back(seed);
        }
        std::vector<rt::OutcomeEpisodeResult> results(cases.size());
        {
          py::gil_scoped_release release;
          for (std::size_t i = 0; i < cases.size(); ++i) {
            config.executive.seed = seeds[i];
            rt::RunOptions options;
            options.listen = false;  // nothing to listen to in an episode
            options.publish = false;  // nor anyone to publish to (the log, if asked, still gets everything)
            if (!log_dir.empty()) options.log_path = log_dir + "/episode_" + std::to_string(i) + ".lcmlog";
            rt::System system(config, options);
            system.SetEpisode(cases[i]);
            system.Run(nullptr);
            results[i] = system.episode_result();
          }
        }
        py::list out;
        for (const auto& r : results) out.append(ResultToDict(r));
        return out;
      },
      py::arg("path"), py::arg("overrides"), py::arg("episodes"), py::arg("log_dir") = "",
      "Runs outcome episodes (rt/outcome_episode.h), one fresh loop each, on the fast clock. An\n"
      "episode is a dict: ball_t [s], pos, vel, spin (3 each), coefficients (13, in the order of\n"
      "opponent_stroke_t.ball_coefficients), pose ('forehand'|'middle'|'backhand', or None: no\n"
      "forced move), move_t [s], seed (executive.seed of its run), optional robot_racket_solid\n"
      "(default True; False: the ball flies through the robot's racket), optional fly_alone (default\n"
      "True: the ball flies on alone once the verdict is settled). Returns one dict per episode:\n"
      "judged, hit, over_net, returned, reward, min_distance, refused, end_t, max_torque_ratio,\n"
      "crossed, cross_t, cross_pos. log_dir: each episode's LCM log as log_dir/episode_<i>.lcmlog.");
}

}  // namespace ttbot::bindings
