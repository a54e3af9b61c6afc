// A structural check of PLY and OBJ files before assimp reads them. assimp 5.2 trusts its
// input: it crashes or asserts on truncated or malformed PLY bodies (binary or ASCII), reads
// a token it cannot parse as 0 (a face of 0 vertices, then an ai_assert in its
// triangulation), and gives an OBJ whose MTL file is missing a default grey that looks like
// a colour. So a PLY is parsed completely here (header and body, every value), and only a
// well-formed file of the subset a scene mesh needs reaches assimp; an OBJ is checked line
// by line.
#include <algorithm>
#include <cctype>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "mmx/scene/scene.hpp"

namespace mmx {

namespace fs = std::filesystem;

/// The most vertices of one face (PLY list or OBJ `f`): real meshes hold triangles and
/// quads; assimp triangulates larger polygons in quadratic time.
constexpr std::uint64_t kMaxFaceVertices = 256;
/// The most vertices or faces of a PLY element (assimp's AI_MAX_VERTICES).
constexpr std::uint64_t kMaxPlyCount = 0x7fffffff;

namespace {

enum class Kind { kSigned, kUnsigned, kReal };

struct Type {
  int size = 0;  // bytes; 0: not a PLY type
  Kind kind = Kind::kSigned;
};

Type typeOf(const std::string& t) {
  if (t == "char" || t == "int8") return {1, Kind::kSigned};
  if (t == "uchar" || t == "uint8") return {1, Kind::kUnsigned};
  if (t == "short" || t == "int16") return {2, Kind::kSigned};
  if (t == "ushort" || t == "uint16") return {2, Kind::kUnsigned};
  if (t == "int" || t == "int32") return {4, Kind::kSigned};
  if (t == "uint" || t == "uint32") return {4, Kind::kUnsigned};
  if (t == "float" || t == "float32") return {4, Kind::kReal};
  if (t == "double" || t == "float64") return {8, Kind::kReal};
  return {};
}

struct Property {
  std::string name;
  bool is_list = false;
  Type count;  // list length type
  Type item;   // scalar or list item type
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

// Splits on spaces and tabs (the separators assimp's PLY parser knows).
std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

bool allDigits(const std::string& t, std::size_t from = 0) {
  return t.size() > from && t.size() - from <= 18 &&
         t.find_first_not_of("0123456789", from) == std::string::npos;
}

/// A decimal number as assimp's fast_atof reads it the same: [-+]digits[.digits][e[-+]digits]
/// (or .digits), at most 18 integer and 40 fraction digits, no hex, inf or nan.
bool decimalToken(const std::string& t) {
  std::size_t i = 0;
  if (i < t.size() && (t[i] == '-' || t[i] == '+')) ++i;
  std::size_t int_digits = 0, frac_digits = 0;
  while (i < t.size() && t[i] >= '0' && t[i] <= '9') ++i, ++int_digits;
  if (i < t.size() && t[i] == '.') {
    ++i;
    while (i < t.size() && t[i] >= '0' && t[i] <= '9') ++i, ++frac_digits;
  }
  // assimp reads 15 fraction digits and skips the rest; its OBJ reader cuts words at 4 KiB.
  if (int_digits + frac_digits == 0 || int_digits > 18 || frac_digits > 40) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '-' || t[i] == '+')) ++i;
    std::size_t exp_digits = 0;
    while (i < t.size() && t[i] >= '0' && t[i] <= '9') ++i, ++exp_digits;
    if (exp_digits == 0 || exp_digits > 3) return false;
  }
  return i == t.size();
}

// The largest magnitude a real of `size` bytes may hold (a margin below FLT_MAX, as assimp's
// float parsing rounds differently from strtod).
double realLimit(int size) { return size == 4 ? 1e38 : 1e300; }

double readReal(const unsigned char* p, int size, bool little) {
  unsigned char b[8];
  for (int i = 0; i < size; ++i) b[i] = p[little ? i : size - 1 - i];
  if (size == 4) {
    float f;
    std::memcpy(&f, b, 4);
    return f;
  }
  double d;
  std::memcpy(&d, b, 8);
  return d;
}

// An integer of the body, either byte order, sign-extended for signed types.
std::int64_t readInteger(const unsigned char* p, Type t, bool little) {
  std::uint64_t v = 0;
  for (int i = 0; i < t.size; ++i)
    v |= static_cast<std::uint64_t>(p[little ? i : t.size - 1 - i]) << (8 * i);
  if (t.kind == Kind::kSigned && t.size < 8 && (v >> (8 * t.size - 1)) & 1u)
    v |= ~std::uint64_t{0} << (8 * t.size);
  return static_cast<std::int64_t>(v);
}

std::int64_t integerMax(Type t) {
  const int bits = 8 * t.size - (t.kind == Kind::kSigned ? 1 : 0);
  return (std::int64_t{1} << bits) - 1;
}

std::string typeName(Type t) {
  if (t.kind == Kind::kReal) return t.size == 4 ? "float" : "double";
  return std::string(t.kind == Kind::kSigned ? "int" : "uint") + std::to_string(8 * t.size);
}

bool isIndexList(const Property& p) {
  return p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index");
}

}  // namespace

/// Throws SceneError unless `file` is a PLY that assimp reads safely: the header is
/// `ply`, `format ascii|binary_little_endian|binary_big_endian 1.0`, comments, then an element
/// `vertex` of scalar properties (x, y, z among them) and an element `face` whose one list is
/// `vertex_indices` (integer count and items; other face properties scalars), then
/// `end_header`. The body must hold exactly the announced rows (ASCII: one row per line, every
/// token a well-formed number of its property's type; binary: nothing after the last row),
/// every real finite, every face 3 to kMaxFaceVertices indices of existing vertices. A file
/// that does not start with "ply" (case-insensitively, as assimp tests it) is left alone
/// unless `expect_ply` (a .ply name): then it is refused.
void checkPlyStructure(const std::string& file, bool expect_ply) {
  std::ifstream in(file, std::ios::binary);
  char magic[3] = {0, 0, 0};
  in.read(magic, 3);
  const auto lower = [](char ch) { return std::tolower(static_cast<unsigned char>(ch)); };
  const bool looks_ply = in.gcount() == 3 && lower(magic[0]) == 'p' && lower(magic[1]) == 'l' &&
                         lower(magic[2]) == 'y';
  if (!looks_ply && !expect_ply) return;
  in.seekg(0);
  std::uint64_t line_number = 0;
  const auto where = [&] { return file + ":" + std::to_string(line_number) + ": "; };
  std::string line;
  std::uint64_t header_bytes = 0;
  bool crlf = false;
  // One header line, without its line end; printable ASCII and tabs only.
  const auto headerLine = [&]() -> bool {
    if (!std::getline(in, line)) return false;
    ++line_number;
    header_bytes += line.size() + 1;
    if (header_bytes > (1u << 16))
      throw SceneError(file + ": corrupt PLY: the header is longer than 64 KiB");
    if (!line.empty() && line.back() == '\r') {
      line.pop_back();
      crlf = true;
    }
    for (unsigned char ch : line)
      if ((ch < 0x20 && ch != '\t') || ch >= 0x7F)
        throw SceneError(where() + "corrupt PLY: the header holds a byte that is not text");
    return true;
  };
  if (!headerLine() || line != "ply")
    throw SceneError(file + ": corrupt PLY: the first line is '" + line.substr(0, 40) +
                     "', expected 'ply'");
  if (!headerLine())
    throw SceneError(file + ": truncated PLY: the header ends after the first line");
  const std::vector<std::string> format_line = splitFields(line);
  if (format_line.size() != 3 || format_line[0] != "format" || format_line[2] != "1.0" ||
      (format_line[1] != "ascii" && format_line[1] != "binary_little_endian" &&
       format_line[1] != "binary_big_endian")) {
    throw SceneError(where() + "corrupt PLY: '" + line.substr(0, 80) +
                     "', expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
  }
  const std::string format = format_line[1];
  const bool ascii = format == "ascii";

  std::vector<Element> elements;
  bool ended = false;
  while (headerLine()) {
    const std::vector<std::string> f = splitFields(line);
    if (f.empty()) throw SceneError(where() + "corrupt PLY: an empty header line");
    const std::string& word = f[0];
    if (word == "comment" || word == "obj_info") continue;
    if (word == "end_header") {
      if (f.size() != 1) throw SceneError(where() + "corrupt PLY: text after end_header");
      ended = true;
      break;
    }
    if (word == "element") {
      if (f.size() != 3 || !allDigits(f[2]))
        throw SceneError(where() + "corrupt PLY: '" + line.substr(0, 80) +
                         "', expected 'element <name> <count>'");
      Element e;
      e.name = f[1];
      e.count = std::stoull(f[2]);
      // Only the elements a mesh needs, in this order: assimp 5.2 crashes on other elements
      // (found by fuzzing: an unknown element before the vertices).
      const char* expected = elements.empty() ? "vertex" : elements.size() == 1 ? "face" : "";
      if (e.name != expected) {
        if (e.name == "vertex" || e.name == "face")
          throw SceneError(where() + "corrupt PLY: element '" + e.name +
                           "' given twice or out of order (expected vertex, then face)");
        throw SceneError(where() + "unsupported PLY element '" + e.name +
                         "' (a scene mesh has a vertex and a face element only)");
      }
      if (e.count > kMaxPlyCount)
        throw SceneError(where() + "corrupt PLY: element '" + e.name + "' announces " + f[2] +
                         " rows, more than " + std::to_string(kMaxPlyCount));
      elements.push_back(e);
      continue;
    }
    if (word == "property") {
      if (elements.empty()) throw SceneError(where() + "corrupt PLY: property before any element");
      Element& e = elements.back();
      Property p;
      if (f.size() == 5 && f[1] == "list") {
        p.is_list = true;
        p.count = typeOf(f[2]);
        p.item = typeOf(f[3]);
        p.name = f[4];
        if (!p.count.size || !p.item.size || p.count.kind == Kind::kReal)
          throw SceneError(where() + "corrupt PLY: '" + line.substr(0, 80) +
                           "', expected 'property list <integer type> <type> <name>'");
      } else if (f.size() == 3 && f[1] != "list") {
        p.item = typeOf(f[1]);
        p.name = f[2];
        if (!p.item.size) throw SceneError(where() + "corrupt PLY: unknown type '" + f[1] + "'");
      } else {
        throw SceneError(where() + "corrupt PLY: '" + line.substr(0, 80) +
                         "', expected 'property <type> <name>' or 'property list ...'");
      }
      for (const Property& q : e.properties)
        if (q.name == p.name)
          throw SceneError(where() + "corrupt PLY: property '" + p.name + "' given twice");
      if (e.name == "vertex" && p.is_list)
        throw SceneError(where() + "unsupported PLY: list property '" + p.name +
                         "' in element 'vertex' (scalars only)");
      if (e.name == "face" && p.is_list && !isIndexList(p))
        throw SceneError(where() + "unsupported PLY: list property '" + p.name +
                         "' in element 'face' (only vertex_indices)");
      if (isIndexList(p) && p.item.kind == Kind::kReal)
        throw SceneError(where() + "corrupt PLY: vertex indices of type " + typeName(p.item) +
                         ", expected an integer type");
      for (const Property& q : e.properties)
        if (isIndexList(q) && isIndexList(p))
          throw SceneError(where() + "corrupt PLY: two vertex index lists in element 'face'");
      e.properties.push_back(p);
      continue;
    }
    // assimp reads an unknown header line as something else and then the body wrongly.
    throw SceneError(where() + "corrupt PLY: unknown header line '" + line.substr(0, 80) + "'");
  }
  if (!ended) throw SceneError(file + ": truncated PLY: the header has no end_header");
  if (crlf && !ascii)
    throw SceneError(file + ": corrupt PLY: a binary PLY header with CR LF line ends");
  if (elements.size() == 1)
    throw SceneError(file + ": corrupt PLY: no element 'face' (a point cloud is not a scene mesh)");
  if (elements.size() != 2)
    throw SceneError(file +
                     ": corrupt PLY: a scene mesh needs an element 'vertex' and then 'face'");
  const Element& vertex = elements[0];
  const Element& face = elements[1];
  for (const char* axis : {"x", "y", "z"}) {
    bool found = false;
    for (const Property& p : vertex.properties) found |= p.name == axis;
    if (!found)
      throw SceneError(file + ": corrupt PLY: element 'vertex' has no property '" + axis + "'");
  }
  bool has_indices = false;
  for (const Property& p : face.properties) has_indices |= isIndexList(p);
  if (!has_indices)
    throw SceneError(file + ": corrupt PLY: element 'face' has no vertex_indices list");
  const std::uint64_t num_vertices = vertex.count;

  const auto rowError = [&](const Element& e, std::uint64_t row, const std::string& why) {
    return SceneError(file + ": corrupt PLY: element '" + e.name + "' row " + std::to_string(row) +
                      ": " + why);
  };
  const auto checkLength = [&](const Element& e, std::uint64_t row, std::int64_t n) {
    if (n < 3 || static_cast<std::uint64_t>(n) > kMaxFaceVertices)
      throw rowError(e, row,
                     "a face of " + std::to_string(n) + " vertices, expected 3 to " +
                         std::to_string(kMaxFaceVertices));
  };
  const auto checkIndex = [&](const Element& e, std::uint64_t row, std::int64_t index) {
    if (index < 0 || static_cast<std::uint64_t>(index) >= num_vertices)
      throw rowError(
          e, row, "uses vertex " + std::to_string(index) + " of " + std::to_string(num_vertices));
  };
  const auto checkReal = [&](const Element& e, std::uint64_t row, const Property& p, double v) {
    if (!std::isfinite(v) || std::abs(v) > realLimit(p.item.size))
      throw rowError(e, row, p.name + " is not finite (" + typeName(p.item) + ")");
  };

  if (ascii) {
    // One row per line, exactly the tokens its properties announce.
    std::string token;
    for (const Element& e : elements) {
      for (std::uint64_t row = 0; row < e.count; ++row) {
        if (!std::getline(in, line)) {
          throw SceneError(file + ": truncated PLY: element '" + e.name + "' announces " +
                           std::to_string(e.count) + " rows, the body ends in row " +
                           std::to_string(row));
        }
        ++line_number;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.size() > (1u << 16))
          throw SceneError(where() + "corrupt PLY: element '" + e.name + "' row " +
                           std::to_string(row) + ": a line longer than 64 KiB");
        for (unsigned char ch : line)
          if ((ch < 0x20 && ch != '\t') || ch >= 0x7F)
            throw SceneError(where() + "corrupt PLY: element '" + e.name + "' row " +
                             std::to_string(row) + " holds a byte that is not text");
        const std::vector<std::string> t = splitFields(line);
        std::size_t k = 0;
        // The next token as a value of type `type`; integers returned exactly.
        const auto value = [&](const Property& p, Type type, std::int64_t& integer) -> double {
          if (k >= t.size())
            throw SceneError(where() + "corrupt PLY: element '" + e.name + "' row " +
                             std::to_string(row) + ": the line ends before property '" + p.name +
                             "'");
          const std::string& s = t[k++];
          const auto bad = [&](const std::string& expected) {
            return SceneError(where() + "corrupt PLY: element '" + e.name + "' row " +
                              std::to_string(row) + ": property '" + p.name + "' is '" +
                              s.substr(0, 40) + "', expected " + expected);
          };
          if (type.kind == Kind::kReal) {
            if (!decimalToken(s)) {
              const char* end = nullptr;
              const double v = std::strtod(s.c_str(), const_cast<char**>(&end));
              if (end != s.c_str() && !std::isfinite(v)) throw bad("a finite number");
              throw bad("a decimal number (" + typeName(type) + ")");
            }
            const double v = std::strtod(s.c_str(), nullptr);
            if (!std::isfinite(v) || std::abs(v) > realLimit(type.size))
              throw bad("a finite number within the range of " + typeName(type));
            return v;
          }
          const bool negative = type.kind == Kind::kSigned && !s.empty() && s[0] == '-';
          if (!allDigits(s, negative ? 1 : 0)) throw bad("an integer (" + typeName(type) + ")");
          integer = std::stoll(s);
          if (integer > integerMax(type) || (negative && -integer > integerMax(type) + 1))
            throw bad("an integer within the range of " + typeName(type));
          return static_cast<double>(integer);
        };
        for (const Property& p : e.properties) {
          std::int64_t n = 0;
          if (!p.is_list) {
            const double v = value(p, p.item, n);
            if (p.item.kind == Kind::kReal) checkReal(e, row, p, v);
            continue;
          }
          value(p, p.count, n);
          if (isIndexList(p)) checkLength(e, row, n);
          if (n < 0 || static_cast<std::uint64_t>(n) > kMaxFaceVertices)
            throw rowError(e, row, "list '" + p.name + "' of " + std::to_string(n) + " items");
          for (std::int64_t i = 0; i < n; ++i) {
            std::int64_t index = 0;
            const double v = value(p, p.item, index);
            if (isIndexList(p)) checkIndex(e, row, index);
            if (p.item.kind == Kind::kReal) checkReal(e, row, p, v);
          }
        }
        if (k != t.size())
          throw SceneError(where() + "corrupt PLY: element '" + e.name + "' row " +
                           std::to_string(row) + ": '" + t[k].substr(0, 40) +
                           "' after the last property (one row per line)");
      }
    }
    // Nothing but white space after the last row.
    char ch;
    while (in.get(ch)) {
      if (ch == '\n') ++line_number;
      if (ch != ' ' && ch != '\t' && ch != '\r' && ch != '\n')
        throw SceneError(where() + "corrupt PLY: text after the last row of element 'face'");
    }
    return;
  }
  const bool little = format == "binary_little_endian";

  // Walk the body: fixed-size elements in one step, lists one row at a time.
  const std::streampos body = in.tellg();
  in.seekg(0, std::ios::end);
  const std::uint64_t size = static_cast<std::uint64_t>(in.tellg() - body);
  in.seekg(body);
  const auto truncated = [&](const Element& e, std::uint64_t row) {
    return SceneError(file + ": truncated PLY: the body is " + std::to_string(size) +
                      " bytes, it ends in row " + std::to_string(row) + " of element '" + e.name +
                      "' (" + std::to_string(e.count) + " announced)");
  };
  // Bounded by the file before anything is read: each row takes at least its fixed bytes.
  {
    std::uint64_t least = 0;
    for (const Element& e : elements) {
      std::uint64_t row = 0;
      for (const Property& p : e.properties)
        row += static_cast<std::uint64_t>(p.is_list ? p.count.size + 3 * p.item.size : p.item.size);
      least += row * e.count;  // both at most 2^31 x ~3 KiB: no overflow
    }
    if (least > size)
      throw SceneError(file + ": truncated PLY: the header announces at least " +
                       std::to_string(least) + " bytes of rows, the body is " +
                       std::to_string(size));
  }
  std::vector<unsigned char> data(size);
  in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(size));
  if (static_cast<std::uint64_t>(in.gcount()) != size)
    throw SceneError(file + ": cannot be read to its end");
  std::uint64_t pos = 0;
  for (const Element& e : elements) {
    for (std::uint64_t row = 0; row < e.count; ++row) {
      for (const Property& p : e.properties) {
        std::int64_t n = 1;
        if (p.is_list) {
          if (pos + static_cast<std::uint64_t>(p.count.size) > size) throw truncated(e, row);
          n = readInteger(&data[pos], p.count, little);
          pos += static_cast<std::uint64_t>(p.count.size);
          if (isIndexList(p)) checkLength(e, row, n);
          if (n < 0 || static_cast<std::uint64_t>(n) > kMaxFaceVertices)
            throw rowError(e, row, "list '" + p.name + "' of " + std::to_string(n) + " items");
        }
        const auto item = static_cast<std::uint64_t>(p.item.size);
        if (static_cast<std::uint64_t>(n) > (size - pos) / item) throw truncated(e, row);
        for (std::int64_t i = 0; i < n; ++i, pos += item) {
          if (p.item.kind == Kind::kReal) {
            checkReal(e, row, p, readReal(&data[pos], p.item.size, little));
          } else if (isIndexList(p)) {
            checkIndex(e, row, readInteger(&data[pos], p.item, little));
          }
        }
      }
    }
  }
  if (pos != size) {
    throw SceneError(file + ": corrupt PLY: " + std::to_string(size - pos) +
                     " bytes after the last row of element 'face'");
  }
}

}  // namespace mmx

namespace mmx {

namespace {

// The OBJ statements other than vertex data, elements and materials (Wavefront's spec).
const std::set<std::string> kObjOtherStatements = {
    "o",    "g",      "s",      "mg",         "cstype",    "deg",      "bmat",
    "step", "curv",   "curv2",  "surf",       "parm",      "trim",     "hole",
    "scrv", "sp",     "end",    "con",        "bevel",     "c_interp", "d_interp",
    "lod",  "usemap", "maplib", "shadow_obj", "trace_obj", "ctech",    "stech"};

// A decimal number (as assimp's fast_atof reads it the same) that is finite in float.
bool finiteNumber(const std::string& t) {
  return decimalToken(t) && std::abs(std::strtod(t.c_str(), nullptr)) <= realLimit(4);
}

// Printable text: no NUL or other control bytes but tab, and CR only at the end (assimp's
// OBJ and MTL parsers read binary garbage out of bounds, and end a line at a CR: a statement
// after one inside a line, e.g. a comment's, would reach assimp unchecked).
bool textLine(const std::string& line) {
  for (std::size_t i = 0; i < line.size(); ++i) {
    const auto ch = static_cast<unsigned char>(line[i]);
    if (ch == '\r' && i + 1 == line.size()) continue;
    if ((ch < 0x20 && ch != '\t') || ch == 0x7F) return false;
  }
  return true;
}

std::vector<std::string> tokens(std::istringstream& ls) {
  std::vector<std::string> out;
  for (std::string t; ls >> t;) out.push_back(t);
  return out;
}

std::string restOf(std::istringstream& ls) {
  std::string r;
  std::getline(ls >> std::ws, r);
  while (!r.empty() && (r.back() == '\r' || r.back() == ' ' || r.back() == '\t')) r.pop_back();
  return r;
}

// The MTL statements assimp reads: colours (1 or 3 values), scalars (1 value), texture maps
// (options, then a file; assimp matches their names case-insensitively).
const std::set<std::string> kMtlColours = {"Ka", "Kd", "Ks", "Ke", "Tf", "Ps"};
const std::set<std::string> kMtlScalars = {"Ns", "Ni", "d",   "Tr",    "illum",  "Pr",
                                           "Pm", "Pc", "Pcr", "aniso", "anisor", "sharpness"};
const std::set<std::string> kMtlMaps = {"map_kd",       "map_ka",   "map_ks", "map_d",  "map_ke",
                                        "map_emissive", "map_bump", "bump",   "map_kn", "norm",
                                        "refl",         "map_disp", "disp",   "map_ns", "map_pr",
                                        "map_pm",       "map_ps",   "decal"};

std::string lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The values a texture option takes (assimp skips that many tokens, across line ends if the
// line has fewer); -1: not an option assimp knows.
int textureOptionValues(const std::string& option) {
  const std::string o = lowercase(option);
  if (o == "-clamp" || o == "-type" || o == "-bm" || o == "-blendu" || o == "-blendv" ||
      o == "-boost" || o == "-texres" || o == "-imfchan")
    return 1;
  if (o == "-mm") return 2;
  if (o == "-o" || o == "-s" || o == "-t") return 3;
  return -1;
}

// Reads an MTL file: its material names; throws on lines assimp would misread. assimp picks
// a statement by its first letters (an unknown word may read as another statement) and
// writes a statement's value into the current material, which is null before the first
// newmtl (a crash: found by fuzzing, tests/fuzz/corpus/mesh/regression-mtl-map-before-newmtl).
void readMtl(const fs::path& path, const std::string& obj, std::set<std::string>& defined) {
  std::ifstream mtl(path, std::ios::binary);
  const std::string name = path.string();
  std::string line;
  bool has_material = false;
  for (std::uint64_t number = 1; std::getline(mtl, line); ++number) {
    const auto bad = [&](const std::string& why) {
      return SceneError(name + ":" + std::to_string(number) + ": corrupt MTL (of " + obj +
                        "): " + why);
    };
    if (!textLine(line)) throw bad("not a text line");
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word.empty() || word[0] == '#') continue;
    if (word == "newmtl") {
      const std::string n = restOf(ls);
      if (n.empty()) throw bad("newmtl without a name");
      defined.insert(n);
      has_material = true;
      continue;
    }
    const bool colour = kMtlColours.count(word) > 0, scalar = kMtlScalars.count(word) > 0;
    const bool map = kMtlMaps.count(lowercase(word)) > 0;
    if (!colour && !scalar && !map) throw bad("unknown statement '" + word.substr(0, 40) + "'");
    if (!has_material) throw bad("'" + word + "' before the first newmtl");
    const std::vector<std::string> args = tokens(ls);
    if (map) {
      std::size_t i = 0;
      while (i < args.size() && args[i][0] == '-') {
        const int n = textureOptionValues(args[i]);
        if (n < 0) throw bad("unknown texture option '" + args[i].substr(0, 40) + "'");
        if (i + 1 + static_cast<std::size_t>(n) >= args.size())
          throw bad("texture option '" + args[i] + "' without its " + std::to_string(n) +
                    " value(s) and a file");
        i += 1 + static_cast<std::size_t>(n);
      }
      if (i >= args.size()) throw bad("'" + word + "' without a file");
      continue;
    }
    if (args.empty()) throw bad("'" + word + "' without a value");
    if (scalar ? args.size() != 1 : args.size() != 1 && args.size() != 3)
      throw bad("'" + word + "' with " + std::to_string(args.size()) + " values, expected " +
                (scalar ? "1" : "1 or 3"));
    for (const std::string& t : args)
      if (!finiteNumber(t)) throw bad("'" + word + "' value '" + t + "' is not a finite number");
  }
}

// One vertex reference of a face: v, v/vt, v//vn or v/vt/vn, 1-based or negative relative.
bool faceRef(const std::string& t, std::int64_t nv, std::int64_t nt, std::int64_t nn) {
  std::int64_t counts[3] = {nv, nt, nn};
  std::size_t start = 0;
  for (int part = 0; part < 3; ++part) {
    const std::size_t slash = t.find('/', start);
    const std::string p =
        t.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (!p.empty() || part == 0) {
      if (p.empty() || p.size() > 18 || p.find_first_not_of("-0123456789") != std::string::npos ||
          p.find('-', 1) != std::string::npos || p == "-")
        return false;
      const std::int64_t i = std::stoll(p);
      if (i == 0 || i > counts[part] || -i > counts[part]) return false;
    }
    if (slash == std::string::npos) return true;
    start = slash + 1;
  }
  return false;  // more than two slashes
}

}  // namespace

/// Throws SceneError if the OBJ file (or an MTL it names) is not the text assimp can read
/// safely: only known statements, finite numbers, faces of at least 3 references to vertices
/// defined before them (assimp reads out of bounds on garbage). Returns the materials its
/// readable MTL files define. An `mtllib` that cannot be read, and a `usemtl` of a material
/// no MTL defines, add a warning: assimp gives such faces its default grey, which would read
/// as a temperature (153 degC by the paper's encoding).
std::set<std::string> checkObjStructure(const std::string& file,
                                        std::vector<std::string>* warnings) {
  std::set<std::string> defined, used;
  std::ifstream in(file, std::ios::binary);
  const fs::path dir = fs::path(file).parent_path();
  std::int64_t nv = 0, nt = 0, nn = 0;
  std::string line;
  for (std::uint64_t number = 1; std::getline(in, line); ++number) {
    const auto bad = [&](const std::string& why) {
      return SceneError(file + ":" + std::to_string(number) + ": corrupt OBJ: " + why);
    };
    if (!textLine(line)) throw bad("not a text line");
    if (!line.empty() && line.back() == '\\') throw bad("line continuation is not supported");
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word.empty() || word[0] == '#') continue;
    if (word == "v" || word == "vt" || word == "vn" || word == "vp") {
      const std::vector<std::string> args = tokens(ls);
      // The counts assimp reads: it skips a 'v' of 5 or 7 values silently, so that every
      // later face index would point one vertex further than here.
      const std::size_t n = args.size();
      const bool count_ok = word == "v"    ? n == 3 || n == 4 || n == 6
                            : word == "vt" ? n == 2 || n == 3
                            : word == "vn" ? n == 3
                                           : n >= 1 && n <= 3;
      if (!count_ok) {
        const char* expected = word == "v"    ? "3, 4 or 6"
                               : word == "vt" ? "2 or 3"
                               : word == "vn" ? "3"
                                              : "1 to 3";
        throw bad("'" + word + "' with " + std::to_string(n) + " values, expected " + expected);
      }
      for (const std::string& t : args)
        if (!finiteNumber(t)) throw bad("vertex value '" + t + "' is not finite");
      if (word == "v" && n == 4) {
        const double w = std::strtod(args[3].c_str(), nullptr);
        for (int a = 0; a < 3; ++a) {
          const double x = std::strtod(args[static_cast<std::size_t>(a)].c_str(), nullptr) / w;
          if (!std::isfinite(x) || std::abs(x) > realLimit(4))
            throw bad("homogeneous vertex with w = '" + args[3] + "': x/w is not finite");
        }
      }
      (word == "v" ? nv : word == "vt" ? nt : word == "vn" ? nn : nt) += word == "vp" ? 0 : 1;
    } else if (word == "f" || word == "l" || word == "p") {
      const std::vector<std::string> refs = tokens(ls);
      if (word == "f" && refs.size() < 3)
        throw bad("a face of " + std::to_string(refs.size()) + " vertices (at least 3)");
      if (refs.empty()) throw bad("'" + word + "' without vertices");
      if (refs.size() > kMaxFaceVertices)
        throw bad("'" + word + "' of " + std::to_string(refs.size()) + " vertices (at most " +
                  std::to_string(kMaxFaceVertices) + ")");
      for (const std::string& r : refs)
        if (!faceRef(r, nv, nt, nn)) throw bad("vertex reference '" + r + "' is not valid here");
    } else if (kObjOtherStatements.count(word)) {
      continue;  // grouping, display and free-form statements: no geometry assimp keeps
    } else if (word == "usemtl") {
      used.insert(restOf(ls));
    } else if (word == "mtllib") {
      // The file assimp opens: the rest of the line as it is (trailing blanks included)
      // after the OBJ's folder and a '/'; if that is no file, <the OBJ's name>.mtl instead.
      std::string lib;
      std::getline(ls >> std::ws, lib);
      if (!lib.empty() && lib.back() == '\r') lib.pop_back();
      const std::size_t slash = file.find_last_of("\\/");
      const std::string folder = slash == std::string::npos ? "" : file.substr(0, slash);
      const std::string path = folder.empty() ? lib : folder + "/" + lib;
      std::error_code ec;
      if (!lib.empty() && fs::is_regular_file(path, ec)) {
        readMtl(path, file, defined);
        continue;
      }
      const std::string fallback =
          file.substr(0, file.size() - std::min<std::size_t>(3, file.size())) + "mtl";
      const bool has_fallback = !lib.empty() && fs::is_regular_file(fallback, ec);
      if (warnings)
        warnings->push_back(file + ": material library '" + lib + "' cannot be read" +
                            (has_fallback ? "; reading " + fallback + " instead (as assimp does)"
                                          : "; its materials have no colour"));
      if (has_fallback) readMtl(fallback, file, defined);
    } else {
      throw bad("unknown statement '" + word + "'");
    }
  }
  for (const std::string& name : used) {
    if (!defined.count(name) && warnings)
      warnings->push_back(file + ": material '" + name +
                          "' is not defined in any readable material library; no colour there");
  }
  return defined;
}

}  // namespace mmx
