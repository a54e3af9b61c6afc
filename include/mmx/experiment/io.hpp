#pragma once
// Files the experiment writes. Everything goes to a temporary name in the same folder and
// is renamed into place when complete, so an interrupted run never leaves a file that
// looks complete.
#include <array>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mmx/scene/mesh.hpp"

namespace mmx {

/// A file or folder that cannot be written (exit code 1 in the CLI).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An output stream to `path`.tmp.<pid> that becomes `path` on commit(); dropped otherwise.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path, bool binary = false);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::ofstream& stream() { return out_; }
  /// Flushes, closes and renames into place; throws OutputError on failure.
  void commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_, tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Writes a whole file atomically.
void writeFileAtomic(const std::string& path, const std::string& content);

/// PLY of a triangle mesh with per-vertex colour (red = temperature byte by convention).
void writeMeshPly(const std::string& path, const TriangleMesh& mesh, bool binary = true);

/// 8-bit RGB PNG (libpng), rows top to bottom.
void writePng(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb);

/// Portable float map (PFM, little endian, one channel), rows as stored (top first; PFM's
/// bottom-to-top order is applied on writing). NaN stays NaN.
void writePfm(const std::string& path, int width, int height, const std::vector<float>& values);

/// A colour map lookup: t in [0, 1] -> RGB (perceptually uniform, "viridis" / "inferno").
std::array<std::uint8_t, 3> colourViridis(double t);
std::array<std::uint8_t, 3> colourInferno(double t);

}  // namespace mmx
