// Mesh files to TriangleMesh with assimp: vertex colours, material (per-face) colours and
// diffuse textures sampled at the vertices all give a colour; the red channel is degC.
#include <assimp/DefaultIOSystem.h>
#include <assimp/material.h>
#include <assimp/mesh.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <stb/stb_image.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>

#include "mmx/scene/scene.hpp"

namespace mmx {

namespace fs = std::filesystem;

// ply_check.cpp
void checkPlyStructure(const std::string& file, bool expect_ply);
std::set<std::string> checkObjStructure(const std::string& file,
                                        std::vector<std::string>* warnings);

Eigen::Affine3d SceneTransformConfig::matrix() const {
  // Rotation taking the file's up axis onto +z.
  Mat3 R_up = Mat3::Identity();
  switch (up_axis) {
    case UpAxis::kZ:
      break;
    case UpAxis::kNegZ:
      R_up = Eigen::AngleAxisd(kPi, Vec3::UnitX()).toRotationMatrix();
      break;
    case UpAxis::kY:  // y -> z, z -> -y
      R_up = Eigen::AngleAxisd(0.5 * kPi, Vec3::UnitX()).toRotationMatrix();
      break;
    case UpAxis::kNegY:
      R_up = Eigen::AngleAxisd(-0.5 * kPi, Vec3::UnitX()).toRotationMatrix();
      break;
    case UpAxis::kX:  // x -> z
      R_up = Eigen::AngleAxisd(-0.5 * kPi, Vec3::UnitY()).toRotationMatrix();
      break;
    case UpAxis::kNegX:
      R_up = Eigen::AngleAxisd(0.5 * kPi, Vec3::UnitY()).toRotationMatrix();
      break;
  }
  // Exact zeros for the quarter turns, so that axis swaps carry no rounding.
  R_up = R_up.unaryExpr([](double x) { return std::abs(x) < 1e-12 ? 0.0 : x; });
  const Mat3 R =
      rotationFromRpy(rpy_deg.x() * kDegToRad, rpy_deg.y() * kDegToRad, rpy_deg.z() * kDegToRad);
  Eigen::Affine3d T = Eigen::Affine3d::Identity();
  T.linear() = R * R_up * scale;
  T.translation() = translation;
  return T;
}

namespace {

constexpr std::uintmax_t kMaxTextureBytes = std::uintmax_t{256} << 20;

/// A decoded RGB(A) image for texture lookups.
struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<unsigned char> pixels;
  bool valid() const { return width > 0 && height > 0; }
  // Nearest texel, wrapping (the common default for mesh textures); v = 0 at the bottom.
  Eigen::Vector3f sample(float u, float v) const {
    u -= std::floor(u);
    v -= std::floor(v);
    const int x = std::min(width - 1, static_cast<int>(u * width));
    const int y = std::min(height - 1, static_cast<int>((1.0f - v) * height));
    const unsigned char* p = &pixels[static_cast<std::size_t>((y * width + x) * channels)];
    return Eigen::Vector3f(p[0], channels > 1 ? p[1] : p[0], channels > 2 ? p[2] : p[0]) / 255.0f;
  }
};

Image decodeImage(const unsigned char* data, int size) {
  Image img;
  // Bounded before decoding: a small file can announce a huge image.
  int w = 0, h = 0, c = 0;
  if (size <= 0 || !stbi_info_from_memory(data, size, &w, &h, &c) || w <= 0 || h <= 0 ||
      static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h) > (std::uint64_t{1} << 26))
    return Image{};
  unsigned char* px = stbi_load_from_memory(data, size, &img.width, &img.height, &img.channels, 0);
  if (!px) return Image{};
  img.pixels.assign(px, px + static_cast<std::size_t>(img.width) * img.height * img.channels);
  stbi_image_free(px);
  return img;
}

Image loadTexture(const aiScene* scene, const aiString& path, const fs::path& mesh_dir,
                  std::vector<std::string>* warnings) {
  if (const aiTexture* tex = scene->GetEmbeddedTexture(path.C_Str())) {
    if (tex->mHeight == 0) {
      return decodeImage(reinterpret_cast<const unsigned char*>(tex->pcData),
                         static_cast<int>(tex->mWidth));
    }
    Image img;
    img.width = static_cast<int>(tex->mWidth);
    img.height = static_cast<int>(tex->mHeight);
    img.channels = 3;
    for (unsigned i = 0; i < tex->mWidth * tex->mHeight; ++i) {
      img.pixels.insert(img.pixels.end(), {tex->pcData[i].r, tex->pcData[i].g, tex->pcData[i].b});
    }
    return img;
  }
  const fs::path file = mesh_dir / path.C_Str();
  // Only a regular file of bounded size (a file's texture name may be /dev/zero or a folder).
  std::error_code ec;
  if (!fs::is_regular_file(file, ec) || fs::file_size(file, ec) > kMaxTextureBytes || ec) {
    if (warnings)
      warnings->push_back("texture " + file.string() +
                          " is not a readable image file (at most 256 MiB); using material colour");
    return Image{};
  }
  std::ifstream in(file, std::ios::binary);
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  Image img = bytes.empty() ? Image{} : decodeImage(bytes.data(), static_cast<int>(bytes.size()));
  if (!img.valid() && warnings)
    warnings->push_back("texture " + file.string() + " cannot be read; using material colour");
  return img;
}

// assimp's file access, for regular files only: an OBJ's material library may name a named
// pipe (assimp would block opening it) or a device.
class RegularFilesOnly : public Assimp::DefaultIOSystem {
 public:
  bool Exists(const char* path) const override {
    std::error_code ec;
    return fs::is_regular_file(path, ec);
  }
  Assimp::IOStream* Open(const char* path, const char* mode = "rb") override {
    if (!Exists(path)) return nullptr;
    return Assimp::DefaultIOSystem::Open(path, mode);
  }
};

}  // namespace

TriangleMesh loadMesh(const SceneConfig& config, const std::string& base_dir,
                      std::vector<std::string>* warnings, std::vector<SourceInfo>* sources) {
  fs::path file = config.mesh;
  if (file.is_relative()) file = fs::path(base_dir) / file;
  const std::string name = file.string();
  std::error_code ec;
  if (!fs::exists(file, ec)) throw SceneError(name + ": no such file");
  if (fs::is_directory(file, ec)) throw SceneError(name + ": is a directory, expected a mesh file");
  if (!fs::is_regular_file(file, ec))
    throw SceneError(name + ": is not a regular file (a device or pipe?), expected a mesh file");
  {
    std::ifstream probe(file, std::ios::binary);
    if (!probe.good()) throw SceneError(name + ": cannot be opened for reading");
  }

  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return std::tolower(ch); });
  // assimp picks its reader by the extension (.ply), or by "ply"/"PLY" at the start.
  checkPlyStructure(name, ext == ".ply");
  const bool is_obj = ext == ".obj";
  const std::set<std::string> obj_materials =
      is_obj ? checkObjStructure(name, warnings) : std::set<std::string>();
  Assimp::Importer importer;
  importer.SetIOHandler(new RegularFilesOnly);  // owned by the importer
  // Keep vertex colours as they are (no normals or UV generation); flatten the node
  // hierarchy so that every mesh is in file coordinates.
  const auto readable = [&](const aiScene* s) {
    if (!s || !s->mRootNode || (s->mFlags & AI_SCENE_FLAGS_INCOMPLETE))
      throw SceneError(name + ": cannot be read as a mesh (" + importer.GetErrorString() + ")");
    return s;
  };
  const aiScene* scene = readable(importer.ReadFile(name, 0));
  // A face without indices is corrupt in every format, and assimp's post-processing aborts on
  // it (pre-transforming counts it as a polygon, triangulating then asserts): found by
  // fuzz_mesh in a binary PLY that assimp's reader parses otherwise than checkPlyStructure.
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi)
    for (unsigned f = 0; f < scene->mMeshes[mi]->mNumFaces; ++f)
      if (scene->mMeshes[mi]->mFaces[f].mNumIndices == 0)
        throw SceneError(name + ": corrupt mesh: face " + std::to_string(f) + " of mesh " +
                         std::to_string(mi) + " has no vertex indices");
  scene = readable(
      importer.ApplyPostProcessing(aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                   aiProcess_PreTransformVertices | aiProcess_SortByPType));

  const Eigen::Affine3d T = config.transform.matrix();
  const TemperatureEncodingConfig& enc = config.temperature;
  const fs::path mesh_dir = file.parent_path();
  std::map<unsigned, Image> textures;  // by material index

  TriangleMesh out;
  bool any_uncoloured = false;
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* mesh = scene->mMeshes[mi];
    if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    const aiMaterial* mat = mesh->mMaterialIndex < scene->mNumMaterials
                                ? scene->mMaterials[mesh->mMaterialIndex]
                                : nullptr;

    // Where this mesh's colour comes from, best first.
    const bool has_vertex_colour = mesh->HasVertexColors(0);
    const Image* texture = nullptr;
    aiColor3D diffuse(0, 0, 0);
    bool has_material_colour = false;
    if (!has_vertex_colour && mat) {
      aiString tex_path;
      if (mesh->HasTextureCoords(0) &&
          mat->GetTexture(aiTextureType_DIFFUSE, 0, &tex_path) == AI_SUCCESS) {
        auto it = textures.find(mesh->mMaterialIndex);
        if (it == textures.end())
          it = textures
                   .emplace(mesh->mMaterialIndex, loadTexture(scene, tex_path, mesh_dir, warnings))
                   .first;
        if (it->second.valid()) texture = &it->second;
      }
      // assimp gives every mesh a default material; count only colours the file set.
      aiString mat_name;
      mat->Get(AI_MATKEY_NAME, mat_name);
      // An OBJ material that no readable MTL defines is assimp's default grey too.
      has_material_colour = mat->Get(AI_MATKEY_COLOR_DIFFUSE, diffuse) == AI_SUCCESS &&
                            std::string(mat_name.C_Str()) != AI_DEFAULT_MATERIAL_NAME &&
                            (!is_obj || obj_materials.count(mat_name.C_Str()));
    }
    const bool coloured = enc.use_colour && (has_vertex_colour || texture || has_material_colour);
    if (!coloured && enc.use_colour) any_uncoloured = true;

    const auto base = static_cast<std::uint32_t>(out.vertices.size());
    for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
      const aiVector3D& v = mesh->mVertices[i];
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) {
        throw SceneError(name + ": corrupt mesh: vertex " + std::to_string(i) + " is (" +
                         std::to_string(v.x) + ", " + std::to_string(v.y) + ", " +
                         std::to_string(v.z) + "), not finite");
      }
      const Vec3f p_world = (T * Vec3(v.x, v.y, v.z)).cast<float>();
      if (!p_world.allFinite()) {
        throw SceneError(name + ": vertex " + std::to_string(i) +
                         " is not finite in float after scene.transform (scale " +
                         std::to_string(config.transform.scale) + ")");
      }
      out.vertices.push_back(p_world);
      Eigen::Vector3f rgb(0, 0, 0);
      if (has_vertex_colour) {
        const aiColor4D& c = mesh->mColors[0][i];
        rgb = Eigen::Vector3f(c.r, c.g, c.b);
      } else if (texture) {
        const aiVector3D& uv = mesh->mTextureCoords[0][i];
        rgb = texture->sample(uv.x, uv.y);
      } else if (has_material_colour) {
        rgb = Eigen::Vector3f(diffuse.r, diffuse.g, diffuse.b);
      }
      const auto byte = [](float x) {
        return static_cast<std::uint8_t>(std::lround(std::clamp(x, 0.0f, 1.0f) * 255.0f));
      };
      out.rgb.push_back({byte(rgb.x()), byte(rgb.y()), byte(rgb.z())});
      // Temperature: the red byte in degC through the configured encoding.
      out.temperature.push_back(coloured
                                    ? static_cast<float>(enc.scale * byte(rgb.x()) + enc.offset)
                                    : static_cast<float>(enc.ambient));
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (int k = 0; k < 3; ++k) {
        // assimp passes out-of-range indices of some formats (PLY) through unchecked.
        if (face.mIndices[k] >= mesh->mNumVertices) {
          throw SceneError(name + ": corrupt mesh: face " + std::to_string(f) + " uses vertex " +
                           std::to_string(face.mIndices[k]) + " of " +
                           std::to_string(mesh->mNumVertices));
        }
        out.indices.push_back(base + face.mIndices[k]);
      }
      out.source.push_back(-1);
    }
  }
  if (out.numTriangles() == 0) throw SceneError(name + ": contains no triangles");
  if (any_uncoloured && warnings) {
    warnings->push_back(name + ": no colour on (part of) the mesh; using the ambient temperature " +
                        std::to_string(enc.ambient) + " degC there");
  }

  std::vector<SourceInfo> info = applyHeatSources(config.heat_sources, config.max_edge, out);
  if (sources) *sources = std::move(info);
  return out;
}

Scene loadScene(const SceneConfig& config, const std::string& base_dir,
                std::vector<std::string>* warnings) {
  std::vector<SourceInfo> sources;
  TriangleMesh mesh = loadMesh(config, base_dir, warnings, &sources);
  return Scene(std::move(mesh), std::move(sources));
}

}  // namespace mmx
