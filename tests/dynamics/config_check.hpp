#pragma once
// A minimal config visitor for the tests: checks every numeric field against its Range and
// collects the failed v.check()s, so a test can assert that the defaults are valid and that
// a bad value is caught, without the experiment module's YAML reader.
#include <string>
#include <vector>

#include "mmx/common/fields.hpp"

namespace mmx::test {

struct ConfigCheck {
  std::vector<std::string> errors;
  std::vector<std::string> keys;
  std::string prefix;

  template <class T>
  void field(const char* key, T& value, const char*, Range range = Range::any()) {
    keys.push_back(prefix + key);
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      if (!range.contains(static_cast<double>(value)))
        errors.push_back(prefix + key + ": must be " + range.describe());
    }
  }
  template <class E>
  void choice(const char* key, E&, const std::vector<Choice<E>>& choices, const char*) {
    keys.push_back(prefix + key);
    if (choices.empty()) errors.push_back(prefix + key + ": no choices");
  }
  template <class S>
  void section(const char* key, S& sub, const char*) {
    const std::string saved = prefix;
    prefix += std::string(key) + ".";
    sub.visit(*this);
    prefix = saved;
  }
  void check(bool ok, const char* key, const std::string& message) {
    if (!ok) errors.push_back(prefix + key + ": " + message);
  }
};

template <class C>
ConfigCheck checkConfig(C& c) {
  ConfigCheck v;
  c.visit(v);
  return v;
}

}  // namespace mmx::test
