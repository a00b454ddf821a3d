// ttbot-rt: the realtime binary.
//
//   ttbot-rt --config FILE [--clock realtime|fast] [--duration SECONDS] [--seed N]
//            [--lcm-url URL] [--summary PATH] [--log PATH] [--status-interval SECONDS]
//            [--print-config] [--check-config]
//
// --print-config prints the merged configuration (the defaults without --config) as commented
// YAML and exits; the build writes the package's default config this way.
// --check-config loads and checks the configuration as a run does — the file, the overrides,
// then the whole System built (the model and calibration files it names, the cross-section
// checks), the wire opened on the config's URL — and exits 0 without running.
//
// Exit codes: 0 success, 2 bad command line or configuration, 1 runtime failure.

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>

#include "common/atomic_file.h"
#include "common/yaml_archive.h"
#include "rt/system.h"

namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

[[noreturn]] void Usage(const char* why) {
  std::fprintf(stderr,
               "ttbot-rt: %s\n"
               "usage: ttbot-rt --config FILE [--clock realtime|fast] [--duration SECONDS] [--seed N]\n"
               "                [--lcm-url URL] [--summary PATH] [--log PATH] [--status-interval SECONDS]\n"
               "                [--print-config] [--check-config]\n",
               why);
  std::exit(2);
}

double ParseDouble(const char* flag, const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0') Usage((std::string(flag) + " expects a number, got '" + text + "'").c_str());
  return v;
}

long long ParseInteger(const char* flag, const char* text) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text, &end, 10);
  if (end == text || *end != '\0' || errno == ERANGE)
    Usage((std::string(flag) + " expects an integer, got '" + text + "'").c_str());
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path, clock, lcm_url, summary_path, log_path;
  // Set only when given: every given value, also a negative one, goes through the config checks.
  std::optional<double> duration;
  std::optional<long long> seed;
  double status_interval = 0;
  bool print_config = false, check_config = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) Usage((a + " needs a value").c_str());
      return argv[++i];
    };
    if (a == "--config") config_path = value();
    else if (a == "--clock") clock = value();
    else if (a == "--duration") duration = ParseDouble("--duration", value());
    else if (a == "--seed") seed = ParseInteger("--seed", value());
    else if (a == "--lcm-url") lcm_url = value();
    else if (a == "--summary") summary_path = value();
    else if (a == "--log") log_path = value();
    else if (a == "--status-interval") status_interval = ParseDouble("--status-interval", value());
    else if (a == "--print-config") print_config = true;
    else if (a == "--check-config") check_config = true;
    else if (a == "--help" || a == "-h") Usage("help");
    else Usage(("unknown argument '" + a + "'").c_str());
  }
  if (config_path.empty() && !print_config)
    Usage("--config FILE is required (`ttbot config path` prints the default)");

  ttbot::rt::SystemConfig config;
  try {
    if (!config_path.empty()) ttbot::common::LoadYamlFile(config_path, &config);
    // Command-line overrides go through the same checks as the file.
    std::string overrides;
    if (!clock.empty()) overrides += "  clock: " + clock + "\n";
    // Shortest round-trip text: std::to_string's 6 decimals would turn 1e-7 s into 0 (= forever).
    if (duration) overrides += "  duration_s: " + ttbot::common::internal::FormatNumber(*duration) + "\n";
    if (seed) overrides += "  seed: " + std::to_string(*seed) + "\n";
    if (!overrides.empty()) ttbot::common::LoadYamlString("executive:\n" + overrides, "command line", &config);
    if (!lcm_url.empty()) config.lcm.url = lcm_url;
  } catch (const ttbot::common::ConfigError& e) {
    std::fprintf(stderr, "ttbot-rt: configuration error: %s\n", e.what());
    return 2;
  }
  if (print_config) {
    std::cout << ttbot::common::ToYaml(config) << "\n";
    return 0;
  }

  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  try {
    ttbot::rt::RunOptions options;
    options.log_path = log_path;
    options.status_interval_s = status_interval;
    ttbot::rt::System system(config, options);
    if (check_config) return 0;
    system.Run(&g_stop);
    std::fputs(system.SummaryText().c_str(), stdout);
    if (!summary_path.empty()) ttbot::common::WriteFileAtomically(summary_path, system.SummaryJson());
  } catch (const ttbot::common::ConfigError& e) {  // a file the config names, e.g. a bad model
    std::fprintf(stderr, "ttbot-rt: configuration error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ttbot-rt: %s\n", e.what());
    return 1;
  }
  return 0;
}
