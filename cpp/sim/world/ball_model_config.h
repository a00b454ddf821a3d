#pragma once
// The simulated ball's coefficients vary per serve around nominal values (balls, humidity and
// table spots vary): the world's richer option on top of the shared model (models/ball_model.h).

#include <algorithm>

#include "common/random.h"
#include "common/serialize.h"
#include "models/ball_model.h"
#include "sim/shared_models.h"

namespace ttbot::sim {

/// Nominal coefficients plus the relative spread with which each serve's ball differs
/// (balls, humidity and table spots vary). A spread s draws the coefficient as
/// nominal · (1 + s · U(−1, 1)), uniform so that the draw is bounded; restitutions are then
/// clipped to [0, 1].
struct BallModelConfig {
  BallCoefficients nominal;
  double k_drag_spread = 0.05;
  double k_magnus_spread = 0.10;
  double restitution_spread = 0.02;
  double friction_spread = 0.10;

  template <class A> void Serialize(A* a) {
    using common::Limits;
    a->Visit("nominal", &nominal, "nominal ball coefficients");
    a->Visit("k_drag_spread", &k_drag_spread, "relative half-width of k_drag per serve [1]", Limits::Range(0.0, 0.9));
    a->Visit("k_magnus_spread", &k_magnus_spread, "relative half-width of k_magnus per serve [1]", Limits::Range(0.0, 0.9));
    a->Visit("restitution_spread", &restitution_spread, "relative half-width of every restitution per serve [1]", Limits::Range(0.0, 0.9));
    a->Visit("friction_spread", &friction_spread, "relative half-width of every friction coefficient per serve [1]", Limits::Range(0.0, 0.9));
  }

  /// One serve's coefficients. Always makes exactly 10 draws from `rng` (fixed stream layout).
  BallCoefficients Draw(common::Rng* rng) const {
    BallCoefficients c = nominal;
    auto scale = [rng](double s) { return 1.0 + s * rng->Uniform(-1.0, 1.0); };
    auto restitution = [&](double e) { return std::clamp(e * scale(restitution_spread), 0.0, 1.0); };
    c.k_drag *= scale(k_drag_spread);
    c.k_magnus *= scale(k_magnus_spread);
    c.table_restitution = restitution(c.table_restitution);
    c.table_friction *= scale(friction_spread);
    c.racket_restitution = restitution(c.racket_restitution);
    c.racket_friction *= scale(friction_spread);
    c.net_restitution = restitution(c.net_restitution);
    c.net_friction *= scale(friction_spread);
    c.floor_restitution = restitution(c.floor_restitution);
    c.floor_friction *= scale(friction_spread);
    return c;
  }
};

}  // namespace ttbot::sim
