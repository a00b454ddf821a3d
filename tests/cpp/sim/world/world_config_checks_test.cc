// Checks across the fields of the world's config that the mutated configs
// (tests/python/test_config_fuzz.py) found missing or unclear: each refusal names the keys.
#include <gtest/gtest.h>

#include <string>

#include "common/yaml_archive.h"
#include "sim/world/world_config.h"

namespace ttbot::sim {
namespace {

std::string ErrorOf(const std::string& yaml) {
  WorldConfig w;
  try {
    common::LoadYamlString(yaml, "world.yaml", &w);
  } catch (const common::ConfigError& e) {
    return e.what();
  }
  return "";
}

// A ball camera listed twice made MuJoCo refuse the scene ("repeated name in camera array"), so
// ttbot-rt exited 1 without naming the config's key.
TEST(WorldConfigChecks, CameraNamesAreDistinct) {
  const std::string cam = "{name: cam_a, position: [-2, 1.6, 2.6], target: [-0.4, 0, 0.9]}";
  EXPECT_EQ(ErrorOf("cameras:\n  ball_cameras: [" + cam + ", " + cam + "]\n"),
            "world.yaml: cameras: ball_cameras[0] and ball_cameras[1] are both named 'cam_a'");
  EXPECT_EQ(ErrorOf("cameras:\n  ball_cameras: [" + cam + "]\n  opponent_cameras: [" + cam + "]\n"),
            "world.yaml: cameras: ball_cameras[0] and opponent_cameras[0] are both named 'cam_a'");
  EXPECT_EQ(ErrorOf("cameras:\n  ball_cameras: [" + cam + "]\n"), "");
}

// A profile list without the player's profile was refused as "no profile named 'A'", naming
// neither key.
TEST(WorldConfigChecks, ThePlayerIsOneOfTheProfiles) {
  const std::string error = ErrorOf("opponent:\n  player: Z\n");
  EXPECT_EQ(error.rfind("world.yaml: opponent: player 'Z' is none of the profiles {", 0), 0u) << error;
}

}  // namespace
}  // namespace ttbot::sim
