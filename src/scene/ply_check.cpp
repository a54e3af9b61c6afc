// A structural check of PLY files before assimp reads them: assimp 5.2 crashes on a
// truncated binary PLY instead of reporting it, so the body's size is verified first.
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mmx/scene/scene.hpp"

namespace mmx {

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
};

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

/// Throws SceneError if `file` is a PLY whose header is malformed or whose binary body is
/// shorter than its header announces. Other files pass unchecked.
void checkPlyStructure(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  std::string magic;
  if (!std::getline(in, magic) || (magic != "ply" && magic != "ply\r")) return;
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
        ls >> p.name;
        if (!p.item_size) throw SceneError(file + ": unknown PLY type in '" + line + "'");
      }
      elements.back().properties.push_back(p);
    } else if (word == "end_header") {
      ended = true;
      break;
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
  const auto badIndex = [&](std::uint64_t face, std::int64_t index) {
    return SceneError(file + ": corrupt PLY: face " + std::to_string(face) + " uses vertex " +
                      std::to_string(index) + " of " + std::to_string(num_vertices));
  };

  if (format == "ascii") {
    // Skip to the faces and check their indices; short bodies are reported by assimp.
    for (const Element& e : elements) {
      const bool faces = e.name == "face";
      for (std::uint64_t i = 0; i < e.count && std::getline(in, line); ++i) {
        if (!faces) continue;
        std::istringstream row(line);
        for (const Property& p : e.properties) {
          if (!p.is_list) {
            std::string skip;
            row >> skip;
            continue;
          }
          std::int64_t n = 0;
          row >> n;
          for (std::int64_t k = 0; k < n; ++k) {
            std::int64_t index = 0;
            if (!(row >> index)) break;
            if (isIndexList(e, p) &&
                (index < 0 || static_cast<std::uint64_t>(index) >= num_vertices))
              throw badIndex(i, index);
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
      pos += row * e.count;
      if (pos > size) break;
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
        pos += static_cast<std::uint64_t>(p.count_size);
        if (pos + n * static_cast<std::uint64_t>(p.item_size) > size) {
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
