// ttbot-rt's configuration file: the bytes are YAML text loaded over the defaults of
// rt::SystemConfig (common/yaml_archive.h), as `ttbot-rt --config FILE` loads it. The only error
// allowed is a ConfigError (what ttbot-rt reports with exit status 2); any other exception
// escapes, and libFuzzer reports it as a crash. (That a loaded config prints and loads back to
// itself is tests/cpp/common/yaml_archive_test.cc's; here it would cost two parses of the whole
// config per input.)

#include <cstdint>
#include <string>

#include "common/yaml_archive.h"
#include "rt/system_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using ttbot::common::ConfigError;
  ttbot::rt::SystemConfig config;
  try {
    ttbot::common::LoadYamlString(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml", &config);
  } catch (const ConfigError&) {  // a refusal, as it should be
  }
  return 0;
}
