#pragma once
// Every key of the config as the visit() lists give it (the same lists that `mmexplore
// validate --reference` prints), with its kind, range and doc, so that tests parameterised
// over "every real-valued key" or "every integer key" cover new keys without an edit.
#include <string>
#include <type_traits>
#include <vector>

#include "mmx/common/fields.hpp"
#include "mmx/common/types.hpp"
#include "mmx/experiment/config.hpp"

namespace mmx::test {

struct KeyInfo {
  enum class Kind { kBool, kInt, kInt64, kReal, kString, kVec3, kList, kChoice };
  std::string path;     // dotted; a list item's keys as "scene.heat_sources[].temperature"
  std::string section;  // dotted path of the enclosing section ("" = top level)
  Kind kind = Kind::kBool;
  Range range;
  std::string doc;
  std::string choice;  // first choice name (kChoice)
  bool in_list = false;
};

class KeyCollector {
 public:
  std::vector<KeyInfo> keys;
  std::vector<std::string> sections;

  template <class T>
  void field(const char* key, T&, const char* doc, Range range = Range::any()) {
    KeyInfo k = info(key, doc);
    k.range = range;
    if constexpr (std::is_same_v<T, bool>) {
      k.kind = KeyInfo::Kind::kBool;
    } else if constexpr (std::is_same_v<T, int>) {
      k.kind = KeyInfo::Kind::kInt;
    } else if constexpr (std::is_integral_v<T>) {
      k.kind = KeyInfo::Kind::kInt64;
    } else if constexpr (std::is_floating_point_v<T>) {
      k.kind = KeyInfo::Kind::kReal;
    } else if constexpr (std::is_same_v<T, std::string>) {
      k.kind = KeyInfo::Kind::kString;
    } else if constexpr (std::is_same_v<T, Vec3>) {
      k.kind = KeyInfo::Kind::kVec3;
    } else {
      k.kind = KeyInfo::Kind::kList;
    }
    keys.push_back(k);
  }
  template <class E>
  void choice(const char* key, E&, const std::vector<Choice<E>>& choices, const char* doc) {
    KeyInfo k = info(key, doc);
    k.kind = KeyInfo::Kind::kChoice;
    k.choice = choices.empty() ? "" : choices.front().name;
    keys.push_back(k);
  }
  template <class S>
  void section(const char* key, S& sub, const char*) {
    const std::string saved = prefix_;
    prefix_ = join(key);
    sections.push_back(prefix_);
    sub.visit(*this);
    prefix_ = saved;
  }
  template <class S>
  void list(const char* key, std::vector<S>&, const char* doc) {
    KeyInfo k = info(key, doc);
    k.kind = KeyInfo::Kind::kList;
    const std::string saved = prefix_;
    const bool saved_in_list = in_list_;
    prefix_ = join(key) + "[]";
    in_list_ = true;
    S item;
    item.visit(*this);
    prefix_ = saved;
    in_list_ = saved_in_list;
  }
  void check(bool, const char*, const std::string&) {}

 private:
  std::string join(const char* key) const {
    return prefix_.empty() ? std::string(key) : prefix_ + "." + key;
  }
  KeyInfo info(const char* key, const char* doc) const {
    KeyInfo k;
    k.path = join(key);
    k.section = prefix_;
    k.doc = doc;
    k.in_list = in_list_;
    return k;
  }
  std::string prefix_;
  bool in_list_ = false;
};

inline const KeyCollector& configKeys() {
  static const KeyCollector c = [] {
    KeyCollector k;
    ExperimentConfig config;
    config.visit(k);
    return k;
  }();
  return c;
}

inline std::vector<KeyInfo> keysOfKind(KeyInfo::Kind kind) {
  std::vector<KeyInfo> out;
  for (const KeyInfo& k : configKeys().keys)
    if (k.kind == kind) out.push_back(k);
  return out;
}

/// The --set path of a key: a list item's keys address item 0 ("scene.heat_sources.0.x").
inline std::string setPath(const std::string& path) {
  std::string p = path;
  for (auto at = p.find("[]"); at != std::string::npos; at = p.find("[]")) p.replace(at, 2, ".0");
  return p;
}
/// The path a problem names: list items as [0].
inline std::string problemPath(const std::string& path) {
  std::string p = path;
  for (auto at = p.find("[]"); at != std::string::npos; at = p.find("[]")) p.replace(at, 2, "[0]");
  return p;
}

/// A gtest-safe name for a dotted key.
inline std::string testName(std::string s) {
  for (char& ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return s;
}

}  // namespace mmx::test
