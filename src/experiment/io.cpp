#include "mmx/experiment/io.hpp"

#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace mmx {

AtomicFile::AtomicFile(std::string path, bool binary)
    : path_(std::move(path)), tmp_(path_ + ".tmp." + std::to_string(::getpid())) {
  out_.open(tmp_, binary ? std::ios::binary | std::ios::out : std::ios::out);
  if (!out_) throw OutputError(path_ + ": cannot be written (" + std::strerror(errno) + ")");
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::remove(tmp_.c_str());
  }
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = out_.good();
  out_.close();
  if (!ok) throw OutputError(path_ + ": write failed (disk full?)");
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw OutputError(path_ + ": cannot be renamed into place (" + std::strerror(errno) + ")");
  committed_ = true;
}

void writeFileAtomic(const std::string& path, const std::string& content) {
  AtomicFile f(path);
  f.stream() << content;
  f.commit();
}

void writeMeshPly(const std::string& path, const TriangleMesh& mesh, bool binary) {
  AtomicFile f(path, binary);
  std::ofstream& out = f.stream();
  out << "ply\nformat " << (binary ? "binary_little_endian" : "ascii") << " 1.0\n"
      << "comment mmexplore scene: red = temperature byte (degC by the config's encoding)\n"
      << "element vertex " << mesh.numVertices() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "element face " << mesh.numTriangles() << "\n"
      << "property list uchar int vertex_indices\nend_header\n";
  if (binary) {
    // The project runs on little-endian machines (x86_64, aarch64); PLY says so in its header.
    for (std::size_t i = 0; i < mesh.numVertices(); ++i) {
      out.write(reinterpret_cast<const char*>(mesh.vertices[i].data()), 3 * sizeof(float));
      out.write(reinterpret_cast<const char*>(mesh.rgb[i].data()), 3);
    }
    for (std::size_t t = 0; t < mesh.numTriangles(); ++t) {
      const std::uint8_t n = 3;
      out.write(reinterpret_cast<const char*>(&n), 1);
      const std::int32_t idx[3] = {static_cast<std::int32_t>(mesh.indices[3 * t]),
                                   static_cast<std::int32_t>(mesh.indices[3 * t + 1]),
                                   static_cast<std::int32_t>(mesh.indices[3 * t + 2])};
      out.write(reinterpret_cast<const char*>(idx), sizeof(idx));
    }
  } else {
    char buf[128];
    for (std::size_t i = 0; i < mesh.numVertices(); ++i) {
      std::snprintf(buf, sizeof(buf), "%.6g %.6g %.6g %d %d %d\n", mesh.vertices[i].x(),
                    mesh.vertices[i].y(), mesh.vertices[i].z(), mesh.rgb[i][0], mesh.rgb[i][1],
                    mesh.rgb[i][2]);
      out << buf;
    }
    for (std::size_t t = 0; t < mesh.numTriangles(); ++t)
      out << "3 " << mesh.indices[3 * t] << " " << mesh.indices[3 * t + 1] << " "
          << mesh.indices[3 * t + 2] << "\n";
  }
  f.commit();
}

void writePng(const std::string& path, int width, int height,
              const std::vector<std::uint8_t>& rgb) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  FILE* fp = std::fopen(tmp.c_str(), "wb");
  if (!fp) throw OutputError(path + ": cannot be written (" + std::strerror(errno) + ")");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(fp);
    std::remove(tmp.c_str());
    throw OutputError(path + ": PNG encoding failed");
  }
  png_init_io(png, fp);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y)
    png_write_row(png, const_cast<png_bytep>(&rgb[static_cast<std::size_t>(3 * y * width)]));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(fp) != 0 || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw OutputError(path + ": cannot be written");
  }
}

void writePfm(const std::string& path, int width, int height, const std::vector<float>& values) {
  AtomicFile f(path, true);
  f.stream() << "Pf\n" << width << " " << height << "\n-1.0\n";
  for (int y = height - 1; y >= 0; --y)
    f.stream().write(reinterpret_cast<const char*>(&values[static_cast<std::size_t>(y * width)]),
                     static_cast<std::streamsize>(width * sizeof(float)));
  f.commit();
}

namespace {

// Piecewise-linear colour maps through 9 samples of matplotlib's viridis and inferno.
std::array<std::uint8_t, 3> lookup(const double (*table)[3], double t) {
  if (!(t >= 0.0)) t = 0.0;
  if (t > 1.0) t = 1.0;
  const double x = t * 8.0;
  const int i = std::min(7, static_cast<int>(x));
  const double f = x - i;
  std::array<std::uint8_t, 3> c{};
  for (int k = 0; k < 3; ++k)
    c[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(
        std::lround(255.0 * ((1.0 - f) * table[i][k] + f * table[i + 1][k])));
  return c;
}

const double kViridis[9][3] = {{0.267, 0.005, 0.329}, {0.283, 0.141, 0.458}, {0.254, 0.265, 0.530},
                               {0.207, 0.372, 0.553}, {0.128, 0.567, 0.551}, {0.134, 0.658, 0.518},
                               {0.267, 0.749, 0.441}, {0.565, 0.842, 0.262}, {0.993, 0.906, 0.144}};
const double kInferno[9][3] = {{0.001, 0.000, 0.014}, {0.094, 0.047, 0.232}, {0.258, 0.039, 0.406},
                               {0.416, 0.090, 0.433}, {0.578, 0.148, 0.404}, {0.736, 0.216, 0.330},
                               {0.865, 0.317, 0.226}, {0.978, 0.557, 0.034}, {0.988, 0.998, 0.645}};

}  // namespace

std::array<std::uint8_t, 3> colourViridis(double t) { return lookup(kViridis, t); }
std::array<std::uint8_t, 3> colourInferno(double t) { return lookup(kInferno, t); }

}  // namespace mmx
