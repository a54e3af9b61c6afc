#pragma once
// Config reflection: every module's config struct lists its keys once, in a member
//
//   template <class V> void visit(V& v) {
//     v.field("resolution", resolution, "voxel edge length (m)", Range::positive());
//     v.choice("no_return", no_return, {{"clear", NoReturn::kClear}, {"ignore", ...}}, "...");
//     v.section("transform", transform, "scene transform");   // nested struct with visit()
//     v.list("heat_sources", heat_sources, "heat sources");     // std::vector of such structs
//     v.check(min_range < max_range, "max_range", "must be greater than min_range");
//   }
//
// and experiment/ (the only module that parses YAML) walks these to read, validate, print
// and document the config. The core never sees YAML. Field types: bool, int, std::int64_t,
// double, std::string, Eigen::Vector3d, std::vector<double>.
//
// Every number goes through its Range: each entry of a Vec3 or list, integers within the
// range and within their C++ type (no wrap from 64 to 32 bits), and real values finite
// unless the key's Range sets `finite = false` (and its doc says what infinity means).
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace mmx {

/// Allowed interval of a numeric config value.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  bool finite = true;  // NaN is never allowed; +-inf only with finite = false

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range nonNegative() {
    return {0.0, std::numeric_limits<double>::infinity(), false, false};
  }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range open(double lo, double hi) { return {lo, hi, true, true}; }
  static Range atLeast(double lo) { return {lo, std::numeric_limits<double>::infinity()}; }

  bool contains(double x) const {
    if (std::isnan(x) || (finite && std::isinf(x))) return false;
    const bool lo_ok = lo_open ? x > lo : x >= lo;
    const bool hi_ok = hi_open ? x < hi : x <= hi;
    return lo_ok && hi_ok;
  }
  bool unbounded() const { return std::isinf(lo) && std::isinf(hi); }

  /// Human-readable form for error messages, e.g. "a number > 0" or "a number in [0, 1]"
  /// (finiteness is said by the reader, see finiteText()).
  std::string describe() const {
    std::ostringstream s;
    s.precision(10);
    if (unbounded()) return "a number";
    if (std::isinf(hi)) {
      s << "a number " << (lo_open ? "> " : ">= ") << lo;
    } else if (std::isinf(lo)) {
      s << "a number " << (hi_open ? "< " : "<= ") << hi;
    } else {
      s << "a number in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    }
    return s.str();
  }
};

/// One named value of an enum-valued key.
template <class E>
struct Choice {
  const char* name;
  E value;
};

}  // namespace mmx
