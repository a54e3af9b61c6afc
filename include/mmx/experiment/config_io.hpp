#pragma once
// YAML for the config structs (the only place in the project that parses YAML): reading with
// every problem reported at once (file, line, column, key, what was expected), `--set`
// overrides by dotted path, and printing of the fully resolved config.
#include <stdexcept>
#include <string>
#include <vector>

namespace mmx {

/// Every problem found in a config (file and overrides); what() joins them, one per line.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<std::string> problems);
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

/// A config file that cannot be opened or is not YAML (exit code 3 in the CLI, not 2).
class ConfigFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// `KEY=VALUE` with KEY a dotted path (`map.resolution`) and VALUE a YAML scalar or flow
/// sequence (`0.05`, `[1, 2, 0.5]`, `cmi_mi`).
struct Override {
  std::string key;
  std::string value;
  std::string text;  // as given, for messages
};

/// Parses `KEY=VALUE`; throws ConfigError on a missing '=' or empty key.
Override parseOverride(const std::string& text);

}  // namespace mmx
