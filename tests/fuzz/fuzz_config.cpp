// libFuzzer target of the config path: YAML text and --set strings -> loadConfig -> the
// up-front resource checks -> the resolved config printed. Input: the YAML text, then
// '\0'-separated KEY=VALUE overrides. Only ConfigError and ConfigFileError may come out.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_common.hpp"
#include "mmx/experiment/config.hpp"
#include "mmx/experiment/resources.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mmx;
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  std::size_t begin = 0;
  while (parts.size() < 9) {
    const std::size_t end = input.find('\0', begin);
    parts.push_back(input.substr(begin, end == std::string::npos ? end : end - begin));
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  const std::string file = fuzz::writeScratch("config.yaml", parts[0]);
  try {
    std::vector<Override> overrides;
    for (std::size_t i = 1; i < parts.size(); ++i) overrides.push_back(parseOverride(parts[i]));
    const ExperimentConfig config = loadConfig(file, overrides);
    checkConfigResources(config);
    (void)configToYaml(config);
    (void)configToJson(config);
  } catch (const ConfigError&) {
  } catch (const ConfigFileError&) {
  }
  return 0;
}
