// A structural check of PLY and OBJ files before assimp reads them: assimp 5.2 crashes on a
// truncated PLY (binary or ASCII) instead of reporting it, so the body is verified first;
// and it gives an OBJ whose MTL file is missing a default grey that looks like a colour.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "mmx/scene/scene.hpp"

namespace mmx {

namespace fs = std::filesystem;

namespace {

int typeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

struct Property {
  std::string name;
  bool is_list = false;
  int count_size = 0;  // list length type
  int item_size = 0;   // scalar or list item type
  bool real = false;   // float or double scalar
};

// A float or double of the body as a double, either byte order.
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

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

// Reads an unsigned list length of `size` bytes, little or big endian.
std::uint64_t readCount(const unsigned char* p, int size, bool little) {
  std::uint64_t v = 0;
  for (int i = 0; i < size; ++i)
    v |= static_cast<std::uint64_t>(p[little ? i : size - 1 - i]) << (8 * i);
  return v;
}

}  // namespace

/// Throws SceneError if `file` is a PLY whose header is malformed, whose body (binary or
/// ASCII) is shorter than its header announces, whose faces name vertices that do not exist,
/// or (ASCII) holds a value that is not a finite number. Other files pass unchecked.
void checkPlyStructure(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  std::string magic;
  // assimp takes any file starting with "ply" for a PLY: so does the check.
  if (!std::getline(in, magic) || magic.rfind("ply", 0) != 0) return;
  if (magic != "ply" && magic != "ply\r")
    throw SceneError(file + ": corrupt PLY: the first line is not 'ply'");
  std::string format;
  std::vector<Element> elements;
  std::string line;
  bool ended = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      ls >> format;
    } else if (word == "element") {
      Element e;
      if (!(ls >> e.name >> e.count))
        throw SceneError(file + ": malformed PLY header line '" + line + "'");
      // Only the elements a mesh needs, once each: assimp 5.2 crashes on other elements
      // (found by fuzzing: an unknown element before the vertices).
      if (e.name != "vertex" && e.name != "face")
        throw SceneError(file + ": unsupported PLY element '" + e.name +
                         "' (a scene mesh has a vertex and a face element only)");
      for (const Element& other : elements)
        if (other.name == e.name)
          throw SceneError(file + ": corrupt PLY: element '" + e.name + "' given twice");
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) throw SceneError(file + ": PLY property before any element");
      Property p;
      std::string type;
      ls >> type;
      if (type == "list") {
        std::string count_type, item_type;
        ls >> count_type >> item_type;
        p.is_list = true;
        p.count_size = typeSize(count_type);
        p.item_size = typeSize(item_type);
        ls >> p.name;
        if (!p.count_size || !p.item_size)
          throw SceneError(file + ": unknown PLY type in '" + line + "'");
      } else {
        p.item_size = typeSize(type);
        p.real = type == "float" || type == "float32" || type == "double" || type == "float64";
        ls >> p.name;
        if (!p.item_size) throw SceneError(file + ": unknown PLY type in '" + line + "'");
      }
      for (const Property& q : elements.back().properties)
        if (q.name == p.name)
          throw SceneError(file + ": corrupt PLY: property '" + p.name + "' given twice");
      elements.back().properties.push_back(p);
    } else if (word == "end_header") {
      ended = true;
      break;
    } else if (word != "comment" && word != "obj_info" && !word.empty()) {
      // assimp reads an unknown header line as something else and then the body wrongly.
      throw SceneError(file + ": corrupt PLY: unknown header line '" + line + "'");
    }
  }
  if (!ended) throw SceneError(file + ": PLY header has no end_header (truncated or not a PLY)");
  // Faces must only name vertices that exist (assimp reads past its array otherwise).
  std::uint64_t num_vertices = 0;
  for (const Element& e : elements)
    if (e.name == "vertex") num_vertices = e.count;
  const auto isIndexList = [](const Element& e, const Property& p) {
    return e.name == "face" && p.is_list &&
           (p.name == "vertex_indices" || p.name == "vertex_index");
  };
  // A face of fewer than 3 vertices is no surface (and trips assimp's triangulation).
  const auto shortFace = [&](std::uint64_t face, std::uint64_t n) {
    return SceneError(file + ": corrupt PLY: face " + std::to_string(face) + " has " +
                      std::to_string(n) + " vertices, at least 3 needed");
  };
  const auto badIndex = [&](std::uint64_t face, std::int64_t index) {
    return SceneError(file + ": corrupt PLY: face " + std::to_string(face) + " uses vertex " +
                      std::to_string(index) + " of " + std::to_string(num_vertices));
  };

  for (const Element& e : elements) {
    if (e.properties.empty() && e.count > 0)
      throw SceneError(file + ": corrupt PLY: element '" + e.name + "' has no properties");
    bool has_indices = false;
    for (const Property& p : e.properties) has_indices |= isIndexList(e, p);
    if (e.name == "face" && e.count > 0 && !has_indices)
      throw SceneError(file + ": corrupt PLY: element 'face' has no vertex_indices list");
  }

  if (format == "ascii") {
    // Walk the whole body token by token: every announced row must be there, every value a
    // number (assimp 5.2 aborts on a short ASCII body, or reads memory it never filled).
    std::string token;
    const auto next = [&](const Element& e, std::uint64_t row, double& value) {
      if (!(in >> token)) {
        throw SceneError(file + ": truncated PLY: element '" + e.name + "' announces " +
                         std::to_string(e.count) + " rows, the body ends in row " +
                         std::to_string(row));
      }
      const char* begin = token.c_str();
      char* end = nullptr;
      value = std::strtod(begin, &end);
      if (end == begin || end != begin + token.size()) {
        throw SceneError(file + ": corrupt PLY: element '" + e.name + "' row " +
                         std::to_string(row) + ": '" + token + "' is not a number");
      }
      if (!std::isfinite(value)) {
        throw SceneError(file + ": corrupt PLY: element '" + e.name + "' row " +
                         std::to_string(row) + ": value '" + token + "' is not finite");
      }
    };
    for (const Element& e : elements) {
      for (std::uint64_t i = 0; i < e.count; ++i) {
        for (const Property& p : e.properties) {
          double v = 0;
          next(e, i, v);
          if (!p.is_list) continue;
          if (v < 0 || v != std::floor(v) || v > 1e6) {
            throw SceneError(file + ": corrupt PLY: element '" + e.name + "' row " +
                             std::to_string(i) + ": list length '" + token + "'");
          }
          const auto n = static_cast<std::int64_t>(v);
          if (isIndexList(e, p) && n < 3) throw shortFace(i, static_cast<std::uint64_t>(n));
          for (std::int64_t k = 0; k < n; ++k) {
            double index = 0;
            next(e, i, index);
            if (isIndexList(e, p) && (index < 0 || index != std::floor(index) ||
                                      index >= static_cast<double>(num_vertices)))
              throw badIndex(i, static_cast<std::int64_t>(std::max(-1.0, std::min(index, 9e18))));
          }
        }
      }
    }
    return;
  }
  if (format != "binary_little_endian" && format != "binary_big_endian")
    throw SceneError(file + ": unknown PLY format '" + format + "'");
  const bool little = format == "binary_little_endian";

  // Walk the body: fixed-size elements in one step, lists one row at a time.
  const std::streampos body = in.tellg();
  in.seekg(0, std::ios::end);
  const std::uint64_t size = static_cast<std::uint64_t>(in.tellg() - body);
  in.seekg(body);
  std::vector<unsigned char> data(size);
  in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(size));
  std::uint64_t pos = 0;
  for (const Element& e : elements) {
    bool fixed = true;
    std::uint64_t row = 0;
    for (const Property& p : e.properties) {
      fixed &= !p.is_list;
      row += static_cast<std::uint64_t>(p.item_size);
    }
    if (fixed) {
      if (row > 0 && e.count > (size - std::min(pos, size)) / row) {
        pos = size + 1;
        break;
      }
      // Every float and double must be finite (assimp would take NaN in silently).
      std::uint64_t offset = 0;
      for (const Property& p : e.properties) {
        if (p.real) {
          for (std::uint64_t i = 0; i < e.count; ++i) {
            const double v = readReal(&data[pos + i * row + offset], p.item_size, little);
            if (!std::isfinite(v)) {
              throw SceneError(file + ": corrupt PLY: element '" + e.name + "' row " +
                               std::to_string(i) + ": " + p.name + " is not finite");
            }
          }
        }
        offset += static_cast<std::uint64_t>(p.item_size);
      }
      pos += row * e.count;
      continue;
    }
    for (std::uint64_t i = 0; i < e.count && pos <= size; ++i) {
      for (const Property& p : e.properties) {
        if (!p.is_list) {
          pos += static_cast<std::uint64_t>(p.item_size);
          continue;
        }
        if (pos + static_cast<std::uint64_t>(p.count_size) > size) {
          pos = size + 1;
          break;
        }
        const std::uint64_t n = readCount(&data[pos], p.count_size, little);
        if (isIndexList(e, p) && n < 3) throw shortFace(i, n);
        pos += static_cast<std::uint64_t>(p.count_size);
        if (n > (size - pos) / static_cast<std::uint64_t>(p.item_size)) {
          pos = size + 1;
          break;
        }
        if (isIndexList(e, p)) {
          for (std::uint64_t k = 0; k < n; ++k) {
            // Indices are read as unsigned: a negative int32 becomes huge and is caught too.
            const std::uint64_t index = readCount(
                &data[pos + k * static_cast<std::uint64_t>(p.item_size)], p.item_size, little);
            if (index >= num_vertices) throw badIndex(i, static_cast<std::int64_t>(index));
          }
        }
        pos += n * static_cast<std::uint64_t>(p.item_size);
      }
    }
  }
  if (pos > size) {
    throw SceneError(file + ": truncated PLY: the body is " + std::to_string(size) +
                     " bytes, shorter than its header announces");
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

// A finite number in the whole token.
bool finiteNumber(const std::string& t) {
  const char* begin = t.c_str();
  char* end = nullptr;
  const double x = std::strtod(begin, &end);
  return end != begin && *end == '\0' && std::isfinite(x);
}

// Printable text: no NUL or other control bytes but tab and CR (assimp's OBJ and MTL
// parsers read binary garbage out of bounds).
bool textLine(const std::string& line) {
  for (unsigned char ch : line)
    if ((ch < 0x20 && ch != '\t' && ch != '\r') || ch == 0x7F) return false;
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

// Reads an MTL file: its material names; throws on lines assimp would misread.
void readMtl(const fs::path& path, const std::string& obj, std::set<std::string>& defined) {
  std::ifstream mtl(path, std::ios::binary);
  const std::string name = path.string();
  std::string line;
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
    } else if (word == "Ka" || word == "Kd" || word == "Ks" || word == "Ke" || word == "Tf" ||
               word == "Ns" || word == "Ni" || word == "d" || word == "Tr" || word == "illum" ||
               word == "Pr" || word == "Pm" || word == "Ps" || word == "Pc" || word == "Pcr" ||
               word == "aniso" || word == "anisor" || word == "sharpness") {
      const std::vector<std::string> args = tokens(ls);
      if (args.empty()) throw bad("'" + word + "' without a value");
      for (const std::string& t : args)
        if (t != "spectral" && t != "xyz" && !finiteNumber(t))
          throw bad("'" + word + "' value '" + t + "' is not a finite number");
    } else if (word.rfind("map_", 0) == 0 || word == "bump" || word == "disp" || word == "decal" ||
               word == "refl" || word == "norm") {
      if (restOf(ls).empty()) throw bad("'" + word + "' without a file");
    } else if (word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ_") !=
               std::string::npos) {
      throw bad("'" + word + "' is not a statement");
    }  // other statements of exporters: ignored by assimp too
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
      const std::size_t lo = word == "vt" || word == "vp" ? 1 : 3;
      const std::size_t hi = word == "v" ? 7 : (word == "vn" ? 3 : 3);
      if (args.size() < lo || args.size() > hi)
        throw bad("'" + word + "' with " + std::to_string(args.size()) + " values");
      for (const std::string& t : args)
        if (!finiteNumber(t)) throw bad("vertex value '" + t + "' is not finite");
      (word == "v" ? nv : word == "vt" ? nt : word == "vn" ? nn : nt) += word == "vp" ? 0 : 1;
    } else if (word == "f" || word == "l" || word == "p") {
      const std::vector<std::string> refs = tokens(ls);
      if (word == "f" && refs.size() < 3)
        throw bad("a face of " + std::to_string(refs.size()) + " vertices (at least 3)");
      if (refs.empty()) throw bad("'" + word + "' without vertices");
      for (const std::string& r : refs)
        if (!faceRef(r, nv, nt, nn)) throw bad("vertex reference '" + r + "' is not valid here");
    } else if (kObjOtherStatements.count(word)) {
      continue;  // grouping, display and free-form statements: no geometry assimp keeps
    } else if (word == "usemtl") {
      used.insert(restOf(ls));
    } else if (word == "mtllib") {
      const std::string lib = restOf(ls);
      const fs::path path = dir / lib;
      std::error_code ec;
      if (lib.empty() || !fs::is_regular_file(path, ec)) {
        if (warnings)
          warnings->push_back(file + ": material library '" + lib +
                              "' cannot be read; its materials have no colour");
        continue;
      }
      readMtl(path, file, defined);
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
