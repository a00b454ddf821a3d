#include "app/bench_striking.h"

#include <random>
#include <vector>

#include "prediction/learned_striking_selector.h"

namespace ttbot::bench {

Result BenchStrikingSelect(double seconds) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> x(-1.9, -1.3), y(-0.8, 0.8), z(0.8, 1.3), r(-0.5, 1.0);
  prediction::StrikingDatabaseConfig cfg;  // U_N = 100
  prediction::LearnedStrikingSelector s(cfg, 3);
  std::vector<prediction::StrikingEntry> d(cfg.capacity - 1);  // N = 99: sigma^2 > 0, every draw taken
  for (auto& e : d) e = {Eigen::Vector3d(x(rng), y(rng), z(rng)), r(rng)};
  std::string why;
  if (!s.database().Set(d, &why)) throw std::logic_error(why);
  prediction::StrikingPointSet set;
  for (int j = 0; j < prediction::StrikingPointSet::kCapacity; ++j) {
    prediction::StrikingPoint h;
    h.t = 0.002 * j;
    h.pos = Eigen::Vector3d(-1.3 - 0.0025 * j, -0.6 + 0.0045 * j, 1.2 - 0.0015 * j);
    set.Push(h);
  }
  prediction::StrikingPoint out;
  Result res = Measure("striking_select", seconds, [&] {
    s.Select(set, &out);
    DoNotOptimize(out.t);
  });
  res.note = "|H| " + std::to_string(set.size) + ", N " + std::to_string(s.database().size()) + " of U_N " +
             std::to_string(cfg.capacity) + ", goal p99 <= " + Num(kStrikingSelectP99GoalUs) + " us";
  res.extra_json = "\"p99_goal_us\": " + Num(kStrikingSelectP99GoalUs);
  return res;
}

}  // namespace ttbot::bench
