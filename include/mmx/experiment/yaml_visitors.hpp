#pragma once
// Visitors that walk the config structs' visit() members (see mmx/common/fields.hpp) to read
// YAML, emit YAML and JSON, and document the keys. Included by experiment/ sources only.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "mmx/common/fields.hpp"
#include "mmx/common/types.hpp"

namespace mmx {

/// Shared state of one read: where values came from, and every problem found.
struct ReadContext {
  std::string file;                                // config file name ("" = none)
  std::map<std::string, std::string> override_of;  // dotted key -> "--set k=v"
  std::map<std::string, std::string> file_of;      // dotted key -> file that set it (includes)
  std::vector<std::string> problems;

  /// The file a key came from: the file that set it or its nearest enclosing section.
  const std::string& fileOf(std::string path) const {
    while (true) {
      const auto it = file_of.find(path);
      if (it != file_of.end()) return it->second;
      const auto cut = path.find_last_of(".[");
      if (cut == std::string::npos) return file;
      path.resize(cut);
    }
  }
};

/// Whether s is well-formed UTF-8 (no overlong forms, no surrogates) without NUL bytes.
inline bool isUtf8Text(const std::string& s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == 0) return false;
    int len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (len == 0 || i + static_cast<std::size_t>(len) > s.size()) return false;
    std::uint32_t cp = len == 1 ? c : c & (0x7F >> len);
    for (int k = 1; k < len; ++k) {
      const auto d = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      if ((d >> 6) != 0x2) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    const std::uint32_t min[] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < min[len] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += static_cast<std::size_t>(len);
  }
  return true;
}

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

/// Reads one YAML mapping into a struct, recording problems instead of stopping.
class YamlReader {
 public:
  YamlReader(const YAML::Node& node, std::string prefix, ReadContext& ctx)
      : node_(node), prefix_(std::move(prefix)), ctx_(ctx) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) {
      problem(node_, prefix_.empty() ? "the document" : prefix_, "expected a mapping of keys");
      bad_ = true;
    }
  }

  template <class T>
  void field(const char* key, T& value, const char* /*doc*/, Range range = Range::any()) {
    const YAML::Node n = take(key);
    if (!n) return;
    const std::string path = join(key);
    if constexpr (std::is_same_v<T, bool>) {
      bool v;
      if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v))
        return expected(n, path, "true or false");
      value = v;
    } else if constexpr (std::is_integral_v<T>) {
      // The range is checked within the target type: 4294967296 for an int is refused, not
      // wrapped to 0.
      const Range r = integerRange<T>(range);
      const std::string what = "an integer" + rangeText(r);
      long long v;
      if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) return expected(n, path, what);
      if (!r.contains(static_cast<double>(v))) return expected(n, path, what);
      value = static_cast<T>(v);
    } else if constexpr (std::is_floating_point_v<T>) {
      double v;
      if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !range.contains(v))
        return expected(n, path, numberText(range));
      value = v;
    } else if constexpr (std::is_same_v<T, std::string>) {
      // Strings end up in file names and in summary.json: UTF-8 without NUL bytes.
      if (!n.IsScalar() || !isUtf8Text(n.Scalar()))
        return expected(n, path, "a string (UTF-8, no NUL bytes)");
      value = n.Scalar();
    } else if constexpr (std::is_same_v<T, Vec3>) {
      const std::string what = "a list of 3 numbers [x, y, z], each " + numberText(range);
      if (!n.IsSequence() || n.size() != 3) return expected(n, path, what);
      Vec3 v;
      for (int i = 0; i < 3; ++i) {
        if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], v[i]) || !range.contains(v[i]))
          return expected(n[i], path + "[" + std::to_string(i) + "]", numberText(range));
      }
      value = v;
    } else if constexpr (IsVector<T>::value) {
      using E = typename T::value_type;
      static_assert(std::is_floating_point_v<E>, "list fields hold real numbers");
      if (!n.IsSequence()) return expected(n, path, "a list of numbers, each " + numberText(range));
      T out;
      for (std::size_t i = 0; i < n.size(); ++i) {
        double x;
        if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], x) || !range.contains(x))
          return expected(n[i], path + "[" + std::to_string(i) + "]", numberText(range));
        out.push_back(static_cast<E>(x));
      }
      value = out;
    } else {
      static_assert(sizeof(T) == 0, "unsupported config field type");
    }
  }

  template <class E>
  void choice(const char* key, E& value, const std::vector<Choice<E>>& choices, const char*) {
    const YAML::Node n = take(key);
    if (!n) return;
    std::string names;
    for (const auto& c : choices) names += (names.empty() ? "" : ", ") + std::string(c.name);
    if (n.IsScalar()) {
      for (const auto& c : choices) {
        if (n.Scalar() == c.name) {
          value = c.value;
          return;
        }
      }
    }
    expected(n, join(key), "one of " + names);
  }

  template <class S>
  void section(const char* key, S& sub, const char*) {
    const YAML::Node n = take(key);
    YamlReader r(n ? n : YAML::Node(), join(key), ctx_);
    sub.visit(r);
    r.finish();
  }

  template <class S>
  void list(const char* key, std::vector<S>& items, const char*) {
    const YAML::Node n = take(key);
    if (!n) return;
    if (n.IsNull()) {
      items.clear();
      return;
    }
    if (!n.IsSequence()) return expected(n, join(key), "a list of mappings");
    std::vector<S> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      S item;
      YamlReader r(n[i], join(key) + "[" + std::to_string(i) + "]", ctx_);
      item.visit(r);
      r.finish();
      out.push_back(item);
    }
    items = out;
  }

  void check(bool ok, const char* key, const std::string& message) {
    if (ok || bad_) return;
    const std::string path = join(key);
    const YAML::Node n = node_ && node_.IsMap() ? node_[key] : YAML::Node();
    // A check relates keys of one section: a --set of any of them is what broke it.
    problem(n, path, message, true);
  }

  /// Reports the keys that no field claimed.
  void finish() {
    if (!node_ || !node_.IsMap() || bad_) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>("");
      if (!seen_.count(key)) {
        std::string known;
        for (const auto& k : order_) known += (known.empty() ? "" : ", ") + k;
        problem(kv.first, join(key.c_str()), "unknown key (known keys here: " + known + ")");
      }
    }
  }

 private:
  YAML::Node take(const char* key) {
    seen_.insert(key);
    order_.push_back(key);
    if (!node_ || !node_.IsMap() || bad_) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node n = node_[key];
    if (!n.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    return n;
  }
  std::string join(const char* key) const {
    return prefix_.empty() ? std::string(key) : prefix_ + "." + key;
  }
  // The range intersected with what the integer type T holds (types narrower than the
  // 64 bits YAML is decoded into; their limits are exact in double).
  template <class T>
  static Range integerRange(Range r) {
    if constexpr (sizeof(T) < sizeof(long long)) {
      const double lo = static_cast<double>(std::numeric_limits<T>::min());
      const double hi = static_cast<double>(std::numeric_limits<T>::max());
      if (!(r.lo >= lo)) r = Range{lo, r.hi, false, r.hi_open};
      if (!(r.hi <= hi)) r = Range{r.lo, hi, r.lo_open, false};
    }
    return r;
  }
  static std::string numberText(const Range& r) {
    const std::string d = r.describe();  // "a number >= 1"
    return r.finite ? "a finite " + d.substr(2) : d;
  }
  static std::string rangeText(const Range& r) {
    if (r.unbounded()) return "";
    std::string d = r.describe();  // "a number >= 1" -> " >= 1"
    return d.substr(std::string("a number").size());
  }
  void expected(const YAML::Node& n, const std::string& path, const std::string& what) {
    // The value as given, cut short: a message stays one readable line.
    const std::string& v = n.IsScalar() ? n.Scalar() : std::string();
    std::string got = n.IsScalar()
                          ? "'" + (v.size() > 80 ? v.substr(0, 77) + "..." : v) + "'"
                          : (n.IsSequence() ? "a list" : (n.IsMap() ? "a mapping" : "nothing"));
    problem(n, path, "expected " + what + ", got " + got);
  }
  void problem(const YAML::Node& n, const std::string& path, const std::string& message,
               bool section_wide = false) {
    std::ostringstream s;
    // Values given with --set are reported as such; others by file, line and column.
    std::string origin;
    for (const auto& kv : ctx_.override_of) {
      const bool inside = path.rfind(kv.first + ".", 0) == 0 || path.rfind(kv.first + "[", 0) == 0;
      const bool contains = kv.first.rfind(path + ".", 0) == 0;  // unknown section made by --set
      if (path == kv.first || inside || contains) origin = kv.second;
    }
    if (origin.empty() && section_wide && !prefix_.empty()) {
      for (const auto& kv : ctx_.override_of)
        if (kv.first.rfind(prefix_ + ".", 0) == 0) origin = kv.second;
    }
    const std::string& file = ctx_.fileOf(path);
    if (!origin.empty()) {
      s << origin << ": ";
    } else if (!file.empty()) {
      s << file;
      if (n && n.Mark().line >= 0) s << ":" << n.Mark().line + 1 << ":" << n.Mark().column + 1;
      s << ": ";
    }
    s << "key '" << path << "': " << message;
    ctx_.problems.push_back(s.str());
  }

  YAML::Node node_;
  std::string prefix_;
  ReadContext& ctx_;
  std::set<std::string> seen_;
  std::vector<std::string> order_;
  bool bad_ = false;
};

/// Writes every key with its current value (the fully resolved config).
class YamlWriter {
 public:
  explicit YamlWriter(YAML::Emitter& out) : out_(out) {}
  template <class T>
  void field(const char* key, T& value, const char* doc, Range = Range::any()) {
    out_ << YAML::Key << key << YAML::Value;
    if constexpr (std::is_same_v<T, Vec3>) {
      out_ << YAML::Flow << YAML::BeginSeq << value.x() << value.y() << value.z() << YAML::EndSeq;
    } else if constexpr (IsVector<T>::value) {
      out_ << YAML::Flow << YAML::BeginSeq;
      for (const auto& x : value) out_ << x;
      out_ << YAML::EndSeq;
    } else {
      out_ << value;
    }
    out_ << YAML::Comment(doc);
  }
  template <class E>
  void choice(const char* key, E& value, const std::vector<Choice<E>>& choices, const char* doc) {
    for (const auto& c : choices)
      if (c.value == value) out_ << YAML::Key << key << YAML::Value << c.name << YAML::Comment(doc);
  }
  template <class S>
  void section(const char* key, S& sub, const char* doc) {
    out_ << YAML::Key << key << YAML::Comment(doc) << YAML::Value << YAML::BeginMap;
    sub.visit(*this);
    out_ << YAML::EndMap;
  }
  template <class S>
  void list(const char* key, std::vector<S>& items, const char* doc) {
    out_ << YAML::Key << key << YAML::Comment(doc) << YAML::Value << YAML::BeginSeq;
    for (auto& item : items) {
      out_ << YAML::BeginMap;
      item.visit(*this);
      out_ << YAML::EndMap;
    }
    out_ << YAML::EndSeq;
  }
  void check(bool, const char*, const std::string&) {}

 private:
  YAML::Emitter& out_;
};

/// The same as JSON (for summary.json).
class JsonWriter {
 public:
  explicit JsonWriter(nlohmann::json& out) : out_(out) {}
  template <class T>
  void field(const char* key, T& value, const char*, Range = Range::any()) {
    if constexpr (std::is_same_v<T, Vec3>) {
      out_[key] = {value.x(), value.y(), value.z()};
    } else {
      out_[key] = value;
    }
  }
  template <class E>
  void choice(const char* key, E& value, const std::vector<Choice<E>>& choices, const char*) {
    for (const auto& c : choices)
      if (c.value == value) out_[key] = c.name;
  }
  template <class S>
  void section(const char* key, S& sub, const char*) {
    nlohmann::json j = nlohmann::json::object();
    JsonWriter w(j);
    sub.visit(w);
    out_[key] = j;
  }
  template <class S>
  void list(const char* key, std::vector<S>& items, const char*) {
    nlohmann::json arr = nlohmann::json::array();
    for (auto& item : items) {
      nlohmann::json j = nlohmann::json::object();
      JsonWriter w(j);
      item.visit(w);
      arr.push_back(j);
    }
    out_[key] = arr;
  }
  void check(bool, const char*, const std::string&) {}

 private:
  nlohmann::json& out_;
};

/// Markdown rows `| key | default | meaning |` for configs/README.md.
class DocWriter {
 public:
  DocWriter(std::ostream& out, std::string prefix) : out_(out), prefix_(std::move(prefix)) {}
  template <class T>
  void field(const char* key, T& value, const char* doc, Range range = Range::any()) {
    std::ostringstream v;
    if constexpr (std::is_same_v<T, Vec3>) {
      v << "[" << value.x() << ", " << value.y() << ", " << value.z() << "]";
    } else if constexpr (IsVector<T>::value) {
      v << "[";
      for (std::size_t i = 0; i < value.size(); ++i) v << (i ? ", " : "") << value[i];
      v << "]";
    } else if constexpr (std::is_same_v<T, bool>) {
      v << (value ? "true" : "false");
    } else {
      v << value;
    }
    std::string allowed = range.unbounded() ? "" : " (" + range.describe().substr(9) + ")";
    row(key, v.str(), doc + allowed);
  }
  template <class E>
  void choice(const char* key, E& value, const std::vector<Choice<E>>& choices, const char* doc) {
    std::string names, current;
    for (const auto& c : choices) {
      names += (names.empty() ? "" : " | ") + std::string(c.name);
      if (c.value == value) current = c.name;
    }
    row(key, current, std::string(doc) + " (" + names + ")");
  }
  template <class S>
  void section(const char* key, S& sub, const char*) {
    DocWriter w(out_, join(key));
    sub.visit(w);
  }
  template <class S>
  void list(const char* key, std::vector<S>& items, const char* doc) {
    row(key, items.empty() ? "[]" : "(" + std::to_string(items.size()) + " items)",
        std::string(doc) + "; each item:");
    S item;
    DocWriter w(out_, join(key) + "[]");
    item.visit(w);
  }
  void check(bool, const char*, const std::string&) {}

 private:
  std::string join(const char* key) const {
    return prefix_.empty() ? std::string(key) : prefix_ + "." + key;
  }
  void row(const char* key, const std::string& def, const std::string& doc) {
    out_ << "| `" << join(key) << "` | `" << def << "` | " << doc << " |\n";
  }
  std::ostream& out_;
  std::string prefix_;
};

}  // namespace mmx
