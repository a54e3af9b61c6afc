#include "mmx/experiment/scene_report.hpp"

#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "mmx/experiment/io.hpp"
#include "mmx/info/view_gain.hpp"
#include "mmx/map/grid.hpp"
#include "mmx/map/ground_truth.hpp"
#include "mmx/scene/scene.hpp"

namespace mmx {

namespace fs = std::filesystem;

namespace {

constexpr double kPlaneCos = 0.9659258;  // cos 15 deg: a triangle "on" a plane orientation

std::string num(double x, int decimals = 2) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, x);
  const std::string s = buf;
  // No "-0.00": a zero is a zero.
  return s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos ? s.substr(1) : s;
}

std::string vec(const Vec3& v, int decimals = 2) {
  return "[" + num(v.x(), decimals) + ", " + num(v.y(), decimals) + ", " + num(v.z(), decimals) +
         "]";
}

// ---------------------------------------------------------------------------------------
// Where the file's colours come from (the order loadMesh uses: vertex colours, a diffuse
// texture, the material's diffuse colour), counted in triangles.

std::string colourSourceOf(const std::string& file) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(file, aiProcess_Triangulate | aiProcess_SortByPType);
  if (!scene) return "unknown (assimp cannot read the file a second time)";
  std::map<std::string, std::size_t> tris;
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* mesh = scene->mMeshes[mi];
    if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    const aiMaterial* mat = mesh->mMaterialIndex < scene->mNumMaterials
                                ? scene->mMaterials[mesh->mMaterialIndex]
                                : nullptr;
    std::string source = "none";
    if (mesh->HasVertexColors(0)) {
      source = "vertex colours";
    } else if (mat) {
      aiString tex;
      aiString name;
      aiColor3D diffuse;
      mat->Get(AI_MATKEY_NAME, name);
      if (mesh->HasTextureCoords(0) &&
          mat->GetTexture(aiTextureType_DIFFUSE, 0, &tex) == AI_SUCCESS)
        source = "texture";
      else if (mat->Get(AI_MATKEY_COLOR_DIFFUSE, diffuse) == AI_SUCCESS &&
               std::string(name.C_Str()) != AI_DEFAULT_MATERIAL_NAME)
        source = "material";
    }
    tris[source] += mesh->mNumFaces;
  }
  std::size_t total = 0;
  for (const auto& [k, n] : tris) total += n;
  if (tris.size() == 1) return tris.begin()->first;
  std::string out;
  for (const auto& [k, n] : tris) {
    if (!out.empty()) out += ", ";
    out += k + " " + num(100.0 * n / std::max<std::size_t>(1, total), 0) + "%";
  }
  return out;
}

// COLLADA's <unit> and <up_axis>: assimp applies both (the unit as a scale, Z_UP/X_UP turned
// into y-up), so scene.transform must not repeat them.
void colladaNotes(const std::string& file, std::vector<std::string>& notes) {
  std::string ext = fs::path(file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  if (ext != ".dae") return;
  std::ifstream in(file);
  std::string head(65536, '\0');
  in.read(&head[0], static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  auto between = [&](const std::string& open, const std::string& close) {
    const auto a = head.find(open);
    if (a == std::string::npos) return std::string();
    const auto b = head.find(close, a + open.size());
    return b == std::string::npos ? std::string()
                                  : head.substr(a + open.size(), b - a - open.size());
  };
  std::string unit;
  const auto u = head.find("<unit");
  if (u != std::string::npos) {
    const auto m = head.find("meter=\"", u);
    if (m != std::string::npos) unit = head.substr(m + 7, head.find('"', m + 7) - m - 7);
  }
  const std::string up = between("<up_axis>", "</up_axis>");
  notes.push_back("COLLADA file: declares <unit meter=\"" + (unit.empty() ? "1 (default)" : unit) +
                  "\"> and <up_axis>" + (up.empty() ? "Y_UP (default)" : up) +
                  "</up_axis>; assimp has already applied both (scaled to metres and turned to "
                  "y-up), so scene.transform must not repeat them. The measurements below are "
                  "of the data as loaded, which is what counts (some files declare an axis their "
                  "data does not use).");
}

// ---------------------------------------------------------------------------------------
// Orientation: the dominant plane normals and the floor.

struct Tri {
  Vec3 n;  // unit normal
  Vec3 c;  // centroid
  double area;
};

std::vector<Tri> fileTriangles(const TriangleMesh& mesh) {
  std::vector<Tri> out;
  out.reserve(mesh.numTriangles());
  for (std::size_t t = 0; t < mesh.numTriangles(); ++t) {
    if (!mesh.source.empty() && mesh.source[t] >= 0) continue;  // inserted or labelled sources
    const Vec3 a = mesh.vertices[mesh.indices[3 * t]].cast<double>();
    const Vec3 b = mesh.vertices[mesh.indices[3 * t + 1]].cast<double>();
    const Vec3 c = mesh.vertices[mesh.indices[3 * t + 2]].cast<double>();
    const Vec3 cr = (b - a).cross(c - a);
    const double len = cr.norm();
    if (!(len > 0.0)) continue;
    out.push_back({cr / len, (a + b + c) / 3.0, 0.5 * len});
  }
  return out;
}

// The most common plane orientation (sign folded), among the triangles accepted by `keep`:
// a histogram over the hemisphere in 2-degree bins, then the area-weighted mean of the normals
// within 8 degrees of the peak.
template <class Keep>
PlaneAxis dominantNormal(const std::vector<Tri>& tris, Keep keep) {
  constexpr int kTheta = 45, kPhi = 180;  // 2 deg bins over theta in [0, 90], phi in [0, 360)
  std::vector<double> hist(kTheta * kPhi, 0.0);
  double total = 0.0;
  for (const Tri& t : tris) {
    total += t.area;
    if (!keep(t.n)) continue;
    const Vec3 n = t.n.z() < 0 ? Vec3(-t.n) : t.n;
    const double theta = std::acos(std::clamp(n.z(), -1.0, 1.0));
    double phi = std::atan2(n.y(), n.x());
    if (phi < 0) phi += 2 * kPi;
    const int i = std::min(kTheta - 1, static_cast<int>(theta / (0.5 * kPi) * kTheta));
    const int j = std::min(kPhi - 1, static_cast<int>(phi / (2 * kPi) * kPhi));
    hist[i * kPhi + j] += t.area;
  }
  const auto peak = std::max_element(hist.begin(), hist.end()) - hist.begin();
  const double theta = (static_cast<int>(peak / kPhi) + 0.5) * (0.5 * kPi) / kTheta;
  const double phi = (static_cast<int>(peak % kPhi) + 0.5) * (2 * kPi) / kPhi;
  const Vec3 d0(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
  Vec3 sum = Vec3::Zero();
  const double cos8 = std::cos(8.0 * kDegToRad);
  for (const Tri& t : tris) {
    if (!keep(t.n)) continue;
    const double c = t.n.dot(d0);
    if (std::abs(c) >= cos8) sum += (c < 0 ? -t.area : t.area) * t.n;
  }
  PlaneAxis a;
  a.normal = sum.norm() > 0 ? Vec3(sum.normalized()) : d0;
  double on = 0.0;
  for (const Tri& t : tris) on += std::abs(t.n.dot(a.normal)) >= kPlaneCos ? t.area : 0.0;
  a.area_share = total > 0 ? on / total : 0.0;
  return a;
}

// Snaps a unit vector to the nearest signed coordinate axis when within `deg` degrees.
Vec3 snapToAxis(const Vec3& v, double deg, double* angle_deg = nullptr) {
  int k = 0;
  v.cwiseAbs().maxCoeff(&k);
  Vec3 axis = Vec3::Zero();
  axis[k] = v[k] < 0 ? -1.0 : 1.0;
  const double angle = std::acos(std::clamp(v.dot(axis), -1.0, 1.0)) / kDegToRad;
  if (angle_deg) *angle_deg = angle;
  return angle <= deg ? axis : v;
}

std::string axisName(const Vec3& v) {
  static const char* names[] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k)
    if (std::abs(std::abs(v[k]) - 1.0) < 1e-12) return std::string(v[k] < 0 ? "-" : "+") + names[k];
  return "tilted " + vec(v, 3);
}

struct UpEstimate {
  Vec3 up;
  int axis = 2;  // which of the plane axes
  double floor = 0.0, top = 0.0;
  std::string why;
};

// Which of the three plane axes is up, and which way: the axis with the most area on planes
// perpendicular to it (floors, ceilings, table tops), preferring the config's +z when it is
// within 15 % of the best; the sign from the scan's asymmetry (surfaces seen from above are
// scanned, their undersides are not) when strong, else from the horizontal surfaces inside
// the room (tables, seats, shelves sit in its lower half).
UpEstimate estimateUp(const std::vector<Tri>& tris, const std::array<PlaneAxis, 3>& axes) {
  std::array<double, 3> perp{}, asym{};
  for (int k = 0; k < 3; ++k) {
    double plus = 0, minus = 0;
    for (const Tri& t : tris) {
      const double c = t.n.dot(axes[k].normal);
      if (c >= kPlaneCos) plus += t.area;
      if (c <= -kPlaneCos) minus += t.area;
    }
    perp[k] = plus + minus;
    asym[k] = perp[k] > 0 ? (plus - minus) / perp[k] : 0.0;
  }
  std::array<double, 3> score{};
  for (int k = 0; k < 3; ++k) score[k] = perp[k] * (1.0 + std::abs(asym[k]));
  int best = static_cast<int>(std::max_element(score.begin(), score.end()) - score.begin());
  std::ostringstream why;
  for (int k = 0; k < 3; ++k) {
    if (k != best && std::abs(axes[k].normal.z()) > 0.985 && score[k] >= 0.85 * score[best]) {
      why << "the config's z is within 15 % of the best plane score; kept. ";
      best = k;
    }
  }
  Vec3 u = axes[best].normal;
  // Extent along u, and the horizontal surfaces strictly inside it.
  double lo = 1e300, hi = -1e300;
  for (const Tri& t : tris) {
    lo = std::min(lo, t.c.dot(u));
    hi = std::max(hi, t.c.dot(u));
  }
  double sign = 0.0;
  if (std::abs(asym[best]) > 0.15) {
    sign = asym[best] > 0 ? 1.0 : -1.0;
    why << "sign from the facing of the horizontal surfaces (" << num(100 * std::abs(asym[best]), 0)
        << " % more area faces one way). ";
  } else {
    const double h = hi - lo, mid = 0.5 * (lo + hi);
    double w = 0, sum = 0;
    for (const Tri& t : tris) {
      const double z = t.c.dot(u);
      if (std::abs(t.n.dot(u)) >= kPlaneCos && z > lo + 0.05 * h && z < hi - 0.05 * h) {
        w += t.area;
        sum += t.area * (z - mid);
      }
    }
    if (w > 0 && std::abs(sum / w) > 0.02 * h) {
      sign = sum < 0 ? 1.0 : -1.0;
      why << "its sign from the horizontal surfaces inside the room (table tops, seats and "
             "shelves sit in its lower half). ";
    } else {
      sign = u.z() < 0 ? -1.0 : 1.0;
      why << "its sign undecided by the geometry (a bare box?): the side nearest the config's "
             "+z taken; check side.png. ";
    }
  }
  u *= sign;
  // The floor: the lowest horizontal level holding at least a quarter of the area of the
  // largest one, in bins of 1/150 of the extent (2 cm in a 3 m room, whatever the units).
  double ulo = 1e300, uhi = -1e300;
  for (const Tri& t : tris) {
    ulo = std::min(ulo, t.c.dot(u));
    uhi = std::max(uhi, t.c.dot(u));
  }
  const double bin = std::max((uhi - ulo) / 150.0, 1e-9);
  const int nb = static_cast<int>((uhi - ulo) / bin) + 1;
  std::vector<double> level(nb, 0.0), level_sum(nb, 0.0);
  for (const Tri& t : tris) {
    if (std::abs(t.n.dot(u)) < kPlaneCos) continue;
    const double z = t.c.dot(u);
    const int b = std::clamp(static_cast<int>((z - ulo) / bin), 0, nb - 1);
    level[b] += t.area;
    level_sum[b] += t.area * z;
  }
  const double biggest = *std::max_element(level.begin(), level.end());
  UpEstimate e;
  e.up = u;
  e.axis = best;
  e.floor = ulo;
  for (int b = 0; b < nb; ++b) {
    if (biggest > 0 && level[b] >= 0.25 * biggest) {
      // Merge the neighbouring bin (a floor that straddles a bin edge).
      double a = level[b], s = level_sum[b];
      if (b + 1 < nb) a += level[b + 1], s += level_sum[b + 1];
      e.floor = s / a;
      break;
    }
  }
  e.top = uhi;
  e.why = why.str();
  return e;
}

// Angles of R = Rz(yaw) Ry(pitch) Rx(roll), degrees, rounded to 0.01 and snapped to exact
// quarter turns.
Vec3 rpyDegrees(const Mat3& R) {
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double pitch = -std::asin(std::clamp(R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  Vec3 out(roll, pitch, yaw);
  for (int k = 0; k < 3; ++k) {
    double d = std::round(out[k] / kDegToRad * 100.0) / 100.0;
    const double q = std::round(d / 90.0) * 90.0;
    if (std::abs(d - q) < 0.05) d = q;
    if (d == -180.0) d = 180.0;
    out[k] = d == 0.0 ? 0.0 : d;
  }
  return out;
}

// The up-axis choice and rpy that give the rotation R_total (file to corrected world).
void decomposeRotation(const Mat3& R_total, SceneTransformConfig& t) {
  using U = SceneTransformConfig::UpAxis;
  double best = -1e300;
  for (U up : {U::kZ, U::kY, U::kX, U::kNegY, U::kNegZ, U::kNegX}) {
    SceneTransformConfig c;
    c.up_axis = up;
    const Mat3 R_up = c.matrix().linear();
    const Mat3 R_rpy = R_total * R_up.transpose();
    if (R_rpy.trace() > best + 1e-9) {
      best = R_rpy.trace();
      t.up_axis = up;
      t.rpy_deg = rpyDegrees(R_rpy);
    }
  }
}

// What the height says about the units: plausible for 1.5 to 40 m from floor to top; else the
// usual unit mistakes (centimetres, millimetres, or a scale applied twice the other way),
// taking the factor that brings it nearest a 3 m room.
void judgeUnits(double height, double& factor, std::string& units) {
  factor = 1.0;
  const auto plausible = [](double h) { return h >= 1.5 && h <= 40.0; };
  if (plausible(height)) {
    units = "metres (floor to top " + num(height, 2) + " m)";
    return;
  }
  static const std::pair<double, const char*> kFactors[] = {
      {0.01, "centimetres"},
      {0.001, "millimetres"},
      {100.0, "hectometres, or a scale of 0.01 too many"},
      {1000.0, "kilometres, or a scale of 0.001 too many"}};
  double best = 1e300;
  const char* what = nullptr;
  for (const auto& [f, name] : kFactors) {
    const double d = std::abs(std::log(height * f / 3.0));
    if (plausible(height * f) && d < best) best = d, factor = f, what = name;
  }
  if (what) {
    units = std::string(what) + ": " + num(height, 3) + " m from floor to top is not a room; " +
            num(height * factor, 2) + " m is";
  } else {
    units = "unclear: " + num(height, 3) + " m from floor to top (a partial scan?)";
  }
}

// ---------------------------------------------------------------------------------------
// Occupancy in the corrected frame.

struct Occupancy {
  GridGeometry g;
  std::vector<std::uint8_t> occ;                        // surface cells
  std::vector<std::uint8_t> src;                        // cells of heat sources
  std::vector<std::vector<std::int64_t>> source_cells;  // per labelled source
  bool at(int x, int y, int z) const {
    return g.inside(Vec3i(x, y, z)) && occ[static_cast<std::size_t>(g.index(x, y, z))];
  }
};

Occupancy voxelize(const Scene& scene, double cell) {
  const Vec3 lo = scene.boundsMin(), hi = scene.boundsMax();
  const double ext = (hi - lo).maxCoeff();
  const double res = std::max(cell, ext / 600.0);
  Occupancy o;
  // Cell centres on whole multiples of the resolution: the floor (at 0) and walls on round
  // coordinates lie inside a cell, never on a face where rounding could drop them.
  const Vec3 origin = ((lo / res).array().floor() - 1.5).matrix() * res;
  const Vec3i dims = (((hi - origin) / res).array().ceil() + 1).cast<int>().matrix();
  o.g = GridGeometry(origin, res, dims);
  const TriangleMesh& m = scene.mesh();
  const GroundTruth gt = voxelizeSurface(o.g, m.vertices, m.indices,
                                         std::vector<float>(m.numVertices(), 0.0f), m.source);
  o.occ.assign(static_cast<std::size_t>(o.g.numCells()), 0);
  o.src.assign(o.occ.size(), 0);
  for (std::int64_t i : gt.cells) o.occ[static_cast<std::size_t>(i)] = 1;
  for (const auto& cells : gt.source_cells)
    for (std::int64_t i : cells) o.src[static_cast<std::size_t>(i)] = 1;
  o.source_cells = gt.source_cells;
  return o;
}

// Inside the scanned volume: rays up and down meet the mesh, and at least three of the four
// horizontal ones.
bool inside(const Scene& scene, const Vec3& p) {
  const double far = 1e4;
  if (!scene.intersect(p, Vec3::UnitZ(), 0.0, far).hit) return false;
  if (!scene.intersect(p, -Vec3::UnitZ(), 0.0, far).hit) return false;
  int hits = 0;
  for (const Vec3& d : {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0)})
    hits += scene.intersect(p, d, 0.0, far).hit;
  return hits >= 3;
}

// The heading (deg, multiple of 45) with the longest free view from p, so the cameras look
// into the room.
double openHeading(const Scene& scene, const Vec3& p) {
  double best = -1, yaw = 0;
  for (int k = 0; k < 8; ++k) {
    const double a = k * 0.25 * kPi;
    const RayHit h = scene.intersect(p, Vec3(std::cos(a), std::sin(a), 0), 0.0, 50.0);
    const double d = h.hit ? h.distance : 50.0;
    if (d > best + 1e-9) best = d, yaw = k * 45.0;
  }
  return yaw;
}

// Greedy: best first, at least `separation` apart.
std::vector<SceneSpot> spread(std::vector<SceneSpot> c, double separation, int max_n) {
  std::stable_sort(c.begin(), c.end(), [](const SceneSpot& a, const SceneSpot& b) {
    return a.clearance > b.clearance;
  });
  std::vector<SceneSpot> out;
  for (const SceneSpot& s : c) {
    if (static_cast<int>(out.size()) >= max_n) break;
    bool far = true;
    for (const SceneSpot& o : out)
      far = far && (o.position - s.position).head<2>().norm() >= separation;
    if (far) out.push_back(s);
  }
  return out;
}

// Room around a footprint (half extents `half`, centred at `mid`): the shortest horizontal
// ray, in 16 directions at three heights, to a surface, less the footprint's own extent in
// that direction; 3 m at most. The floor never counts, unlike a point-to-surface distance.
double sideClearance(const Scene& scene, const Vec3& mid, const Vec3& half) {
  double least = 3.0;
  for (double z : {0.15, 0.5, 1.0}) {
    for (int k = 0; k < 16; ++k) {
      const double a = k * kPi / 8;
      const Vec3 d(std::cos(a), std::sin(a), 0.0);
      const double support = half.x() * std::abs(d.x()) + half.y() * std::abs(d.y());
      const RayHit h = scene.intersect(Vec3(mid.x(), mid.y(), z), d, 0.0, support + 3.0);
      if (h.hit) least = std::min(least, h.distance - support);
    }
  }
  return std::max(0.0, least);
}

// Free floor spots for a person of `posture` (footprint from the geometry that insertion
// builds): no surface cell overlapping the person's box from 10 cm above the floor (the cells
// give up to one cell of margin), floor under at least 80 % of the footprint, inside the scan.
std::vector<SceneSpot> floorSpots(const Scene& scene, const Occupancy& o, Posture posture,
                                  const SceneReportOptions& opt) {
  Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
  for (const PartBox& b : personParts(posture)) {
    lo = lo.cwiseMin(b.center - 0.5 * b.size);
    hi = hi.cwiseMax(b.center + 0.5 * b.size);
  }
  const double margin = 0.0, step = 0.1;  // the cells add up to one cell of margin
  std::vector<SceneSpot> cand;
  const GridGeometry& g = o.g;
  const Vec3 bmin = scene.boundsMin(), bmax = scene.boundsMax();
  for (double yaw : {0.0, 90.0}) {
    const bool turned = yaw != 0.0;
    // Footprint of the base frame rotated by yaw (a quarter turn swaps x and y).
    const Vec3 flo = turned ? Vec3(-hi.y(), lo.x(), lo.z()) : lo;
    const Vec3 fhi = turned ? Vec3(-lo.y(), hi.x(), hi.z()) : hi;
    for (double x = bmin.x(); x <= bmax.x(); x += step) {
      for (double y = bmin.y(); y <= bmax.y(); y += step) {
        const Vec3 a(x + flo.x() - margin, y + flo.y() - margin, 0.1);
        const Vec3 b(x + fhi.x() + margin, y + fhi.y() + margin, fhi.z() + margin);
        const Vec3i ca = g.cellOf(a), cb = g.cellOf(b);
        bool blocked = false;
        for (int cz = ca.z(); cz <= cb.z() && !blocked; ++cz)
          for (int cy = ca.y(); cy <= cb.y() && !blocked; ++cy)
            for (int cx = ca.x(); cx <= cb.x() && !blocked; ++cx) blocked = o.at(cx, cy, cz);
        if (blocked) continue;
        int floor = 0, n = 0;
        const int fz0 = g.cellOf(Vec3(0, 0, -0.1)).z(), fz1 = g.cellOf(Vec3(0, 0, 0.0)).z();
        const Vec3i fa = g.cellOf(Vec3(x + flo.x(), y + flo.y(), 0));
        const Vec3i fb = g.cellOf(Vec3(x + fhi.x(), y + fhi.y(), 0));
        for (int cy = fa.y(); cy <= fb.y(); ++cy) {
          for (int cx = fa.x(); cx <= fb.x(); ++cx) {
            bool any = false;
            for (int cz = fz0; cz <= fz1; ++cz) any = any || o.at(cx, cy, cz);
            floor += any;
            ++n;
          }
        }
        if (n == 0 || floor < 0.8 * n) continue;
        const Vec3 mid(x + 0.5 * (flo.x() + fhi.x()), y + 0.5 * (flo.y() + fhi.y()),
                       0.5 * fhi.z() + 0.05);
        if (!inside(scene, mid)) continue;
        SceneSpot s;
        s.position = Vec3(x, y, 0.0);
        s.yaw_deg = yaw;
        s.clearance = sideClearance(scene, mid, 0.5 * (fhi - flo));
        cand.push_back(s);
      }
    }
  }
  // Spread by the footprints' centres (the base of a lying person is at its feet), then back.
  const auto centre = [&](const SceneSpot& s) {
    const bool turned = s.yaw_deg != 0.0;
    const Vec3 flo = turned ? Vec3(-hi.y(), lo.x(), 0) : Vec3(lo.x(), lo.y(), 0);
    const Vec3 fhi = turned ? Vec3(-lo.y(), hi.x(), 0) : Vec3(hi.x(), hi.y(), 0);
    return Vec3(0.5 * (flo + fhi));
  };
  for (SceneSpot& s : cand) s.position += centre(s);
  std::vector<SceneSpot> out = spread(cand, 1.5, opt.max_spots);
  for (SceneSpot& s : out) s.position -= centre(s);
  return out;
}

// ---------------------------------------------------------------------------------------
// Images: a metre grid, occupancy, heat sources, suggestions.

struct Canvas {
  int w, h;
  std::vector<std::uint8_t> rgb;
  Canvas(int w_in, int h_in)
      : w(w_in), h(h_in), rgb(static_cast<std::size_t>(w_in) * h_in * 3, 255) {}
  void set(int x, int y, std::array<std::uint8_t, 3> c) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    std::copy(c.begin(), c.end(), rgb.begin() + (static_cast<std::size_t>(y) * w + x) * 3);
  }
  std::array<std::uint8_t, 3> get(int x, int y) const {
    const auto* p = &rgb[(static_cast<std::size_t>(y) * w + x) * 3];
    return {p[0], p[1], p[2]};
  }
  void disc(double cx, double cy, double r, std::array<std::uint8_t, 3> c, bool ring = false) {
    for (int y = static_cast<int>(cy - r - 1); y <= cy + r + 1; ++y)
      for (int x = static_cast<int>(cx - r - 1); x <= cx + r + 1; ++x) {
        const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
        if (ring ? std::abs(d - r) <= 1.0 : d <= r) set(x, y, c);
      }
  }
  void rect(double x0, double y0, double x1, double y1, std::array<std::uint8_t, 3> c) {
    if (x0 > x1) std::swap(x0, x1);
    if (y0 > y1) std::swap(y0, y1);
    for (int y = static_cast<int>(y0); y <= y1; ++y)
      for (int x = static_cast<int>(x0); x <= x1; ++x)
        if (x <= x0 + 1 || x >= x1 - 1 || y <= y0 + 1 || y >= y1 - 1) set(x, y, c);
  }
};

constexpr std::array<std::uint8_t, 3> kGrid{200, 214, 236}, kAxis{120, 140, 190},
    kFloor{222, 222, 222}, kObstacle{110, 110, 110}, kAtAltitude{25, 25, 25}, kSource{230, 40, 40},
    kStart{30, 90, 230}, kStand{20, 160, 60}, kLie{240, 140, 0};

// Maps world (a, b) to pixels: `a` along the image x, `b` up the image.
struct View {
  double a0, b1, ppm;  // world a at pixel 0, world b at the top row, pixels per metre
  double px(double a) const { return (a - a0) * ppm; }
  double py(double b) const { return (b1 - b) * ppm; }
};

// Digits and minus sign, 3 x 5 pixels, rows top to bottom, bit 2 = left column.
constexpr std::array<std::array<std::uint8_t, 5>, 11> kGlyphs{{{7, 5, 5, 5, 7},
                                                               {2, 6, 2, 2, 7},
                                                               {7, 1, 7, 4, 7},
                                                               {7, 1, 7, 1, 7},
                                                               {5, 5, 7, 1, 1},
                                                               {7, 4, 7, 1, 7},
                                                               {7, 4, 7, 5, 7},
                                                               {7, 1, 1, 1, 1},
                                                               {7, 5, 7, 5, 7},
                                                               {7, 5, 7, 1, 7},
                                                               {0, 0, 7, 0, 0}}};

// Text of digits and '-' at pixel scale 2 (8 px per glyph), top-left corner at (x, y).
void text(Canvas& c, int x, int y, const std::string& s, std::array<std::uint8_t, 3> col) {
  for (char ch : s) {
    const int g = ch == '-' ? 10 : ch - '0';
    if (g < 0 || g > 10) continue;
    for (int r = 0; r < 5; ++r)
      for (int k = 0; k < 3; ++k)
        if (kGlyphs[g][r] & (4 >> k))
          for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) c.set(x + 2 * k + dx, y + 2 * r + dy, col);
    x += 8;
  }
}

// The image with a left and a bottom margin labelling every metre of the grid.
Canvas withMetreLabels(const Canvas& c, const View& v) {
  constexpr int kLeft = 36, kBottom = 16;
  Canvas out(c.w + kLeft, c.h + kBottom);
  for (int y = 0; y < c.h; ++y)
    for (int x = 0; x < c.w; ++x) out.set(x + kLeft, y, c.get(x, y));
  const std::array<std::uint8_t, 3> ink{70, 80, 100};
  const int step = v.ppm < 24 ? 2 : 1;  // every other metre when they would touch
  for (int m = static_cast<int>(std::ceil(v.a0)); v.px(m) < c.w; ++m) {
    if (m % step) continue;
    const std::string s = std::to_string(m);
    text(out, kLeft + static_cast<int>(v.px(m)) - static_cast<int>(s.size()) * 4, c.h + 3, s, ink);
  }
  for (int m = static_cast<int>(std::floor(v.b1)); v.py(m) < c.h; --m) {
    if (m % step) continue;
    const std::string s = std::to_string(m);
    text(out, kLeft - 4 - static_cast<int>(s.size()) * 8, static_cast<int>(v.py(m)) - 5, s, ink);
  }
  return out;
}

void grid(Canvas& c, const View& v) {
  for (int y = 0; y < c.h; ++y) {
    for (int x = 0; x < c.w; ++x) {
      const double a = v.a0 + (x + 0.5) / v.ppm, b = v.b1 - (y + 0.5) / v.ppm;
      const double half = 0.5 / v.ppm;
      const bool on_a = std::abs(a - std::round(a)) < half,
                 on_b = std::abs(b - std::round(b)) < half;
      if (!(on_a || on_b)) continue;
      const bool axis = (on_a && std::abs(a) < half) || (on_b && std::abs(b) < half);
      if (c.get(x, y) == std::array<std::uint8_t, 3>{255, 255, 255} || c.get(x, y) == kFloor ||
          axis)
        c.set(x, y, axis ? kAxis : kGrid);
    }
  }
}

std::vector<std::string> drawViews(const SceneReport& r, const Scene& scene, const Occupancy& o,
                                   const std::string& dir) {
  const GridGeometry& g = o.g;
  const double ppm =
      std::clamp(std::round(900.0 / ((g.dims.head<2>().cast<double>().maxCoeff()) * g.resolution)),
                 10.0, 100.0);
  const int ppc = std::max(1, static_cast<int>(std::lround(ppm * g.resolution)));
  const double scale = ppc / g.resolution;  // exact pixels per metre
  const Vec3 top_corner = g.maxCorner();
  const double floor_cut = 0.15, ceiling_cut = 0.25;
  const int za0 = g.cellOf(Vec3(0, 0, r.flight_altitude - 0.3)).z();
  const int za1 = g.cellOf(Vec3(0, 0, r.flight_altitude + 0.3)).z();
  std::vector<std::string> written;

  // Top: floor (light), obstacles between floor and ceiling (grey), at flight altitude
  // (black), heat sources (red), start poses (blue, ring = clearance), people spots.
  // Floor and ceiling per column: its lowest surface below the flight band and its highest
  // above it (the plane at 0 and the room's height where a column has none), so that a cave's
  // uneven floor and arching crown are not drawn as obstacles; a room's are its planes.
  {
    Canvas c(g.dims.x() * ppc, g.dims.y() * ppc);
    const View v{g.origin.x(), top_corner.y(), scale};
    for (int cy = 0; cy < g.dims.y(); ++cy) {
      for (int cx = 0; cx < g.dims.x(); ++cx) {
        int lowest = -1, highest = -1;
        for (int cz = 0; cz < g.dims.z(); ++cz)
          if (o.at(cx, cy, cz)) {
            if (lowest < 0) lowest = cz;
            highest = cz;
          }
        // (A ceiling within a cell of the room's height is the room's: its views stay as they
        // were; a floor cell's centre lies at 0 in a room.)
        double floor_z = 0.0, ceiling_z = r.height;
        if (lowest >= 0 && lowest < za0)
          floor_z = std::max(floor_z, g.center(Vec3i(cx, cy, lowest)).z());
        if (highest > za1) ceiling_z = std::min(ceiling_z, g.center(Vec3i(cx, cy, highest)).z());
        if (ceiling_z >= r.height - g.resolution) ceiling_z = r.height;
        // A column's own floor is measured from the top of its lowest cell: its surface may lie
        // anywhere in that cell and cross into the next one.
        const double floor_top = floor_z > 0.0 ? floor_z + 0.5 * g.resolution : 0.0;
        const int zf = g.cellOf(Vec3(0, 0, floor_top + floor_cut)).z();
        const int zc = g.cellOf(Vec3(0, 0, ceiling_z - ceiling_cut)).z();
        bool floor = false, obstacle = false, altitude = false, source = false;
        for (int cz = lowest; cz >= 0 && cz <= highest; ++cz) {
          if (!o.at(cx, cy, cz)) continue;
          source = source || o.src[static_cast<std::size_t>(g.index(cx, cy, cz))];
          if (cz < zf)
            floor = true;
          else if (cz <= zc)
            obstacle = true;
          if (cz >= za0 && cz <= za1) altitude = true;
        }
        std::array<std::uint8_t, 3> col{255, 255, 255};
        if (floor) col = kFloor;
        if (obstacle) col = kObstacle;
        if (altitude) col = kAtAltitude;
        if (source) col = kSource;
        for (int y = 0; y < ppc; ++y)
          for (int x = 0; x < ppc; ++x) c.set(cx * ppc + x, (g.dims.y() - 1 - cy) * ppc + y, col);
      }
    }
    grid(c, v);
    for (const SourceInfo& s : scene.sources())
      c.disc(v.px(s.position.x()), v.py(s.position.y()), 0.12 * scale, kSource);
    for (const SceneSpot& s : r.start_poses) {
      c.disc(v.px(s.position.x()), v.py(s.position.y()), r.clearance * scale, kStart, true);
      c.disc(v.px(s.position.x()), v.py(s.position.y()), 0.08 * scale, kStart);
      const double a = s.yaw_deg * kDegToRad;
      for (double t = 0; t < 0.4; t += 0.5 / scale)
        c.disc(v.px(s.position.x() + t * std::cos(a)), v.py(s.position.y() + t * std::sin(a)), 1.0,
               kStart);
    }
    const auto footprint = [&](const SceneSpot& s, Posture p, std::array<std::uint8_t, 3> col) {
      Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
      for (const PartBox& b : personParts(p)) {
        lo = lo.cwiseMin(b.center - 0.5 * b.size);
        hi = hi.cwiseMax(b.center + 0.5 * b.size);
      }
      const bool turned = s.yaw_deg != 0.0;
      const Vec3 flo = turned ? Vec3(-hi.y(), lo.x(), 0) : lo,
                 fhi = turned ? Vec3(-lo.y(), hi.x(), 0) : hi;
      c.rect(v.px(s.position.x() + flo.x()), v.py(s.position.y() + flo.y()),
             v.px(s.position.x() + fhi.x()), v.py(s.position.y() + fhi.y()), col);
    };
    for (const SceneSpot& s : r.standing_spots) footprint(s, Posture::kStanding, kStand);
    for (const SceneSpot& s : r.lying_spots) footprint(s, Posture::kLying, kLie);
    const std::string path = dir + "/top.png";
    const Canvas labelled = withMetreLabels(c, v);
    writePng(path, labelled.w, labelled.h, labelled.rgb);
    written.push_back(path);
  }
  // Side (x-z): cells along y counted, darker = more; heat sources as bars; start poses.
  {
    Canvas c(g.dims.x() * ppc, g.dims.z() * ppc);
    const View v{g.origin.x(), top_corner.z(), scale};
    for (int cz = 0; cz < g.dims.z(); ++cz) {
      for (int cx = 0; cx < g.dims.x(); ++cx) {
        int n = 0;
        bool source = false;
        for (int cy = 0; cy < g.dims.y(); ++cy) {
          if (!o.at(cx, cy, cz)) continue;
          ++n;
          source = source || o.src[static_cast<std::size_t>(g.index(cx, cy, cz))];
        }
        if (n == 0) continue;
        const double t = std::min(1.0, std::log1p(n) / std::log1p(0.5 * g.dims.y()));
        const auto l = static_cast<std::uint8_t>(215 - 190 * t);
        const std::array<std::uint8_t, 3> col =
            source ? kSource : std::array<std::uint8_t, 3>{l, l, l};
        for (int y = 0; y < ppc; ++y)
          for (int x = 0; x < ppc; ++x) c.set(cx * ppc + x, (g.dims.z() - 1 - cz) * ppc + y, col);
      }
    }
    grid(c, v);
    for (const SceneSpot& s : r.start_poses) {
      c.disc(v.px(s.position.x()), v.py(s.position.z()), r.clearance * scale, kStart, true);
      c.disc(v.px(s.position.x()), v.py(s.position.z()), 0.08 * scale, kStart);
    }
    const std::string path = dir + "/side.png";
    const Canvas labelled = withMetreLabels(c, v);
    writePng(path, labelled.w, labelled.h, labelled.rgb);
    written.push_back(path);
  }
  return written;
}

nlohmann::json j3(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json spotsJson(const std::vector<SceneSpot>& spots) {
  nlohmann::json a = nlohmann::json::array();
  for (const SceneSpot& s : spots)
    a.push_back({{"position", j3(s.position)}, {"yaw_deg", s.yaw_deg}, {"clearance", s.clearance}});
  return a;
}

std::string upAxisName(SceneTransformConfig::UpAxis u) {
  using U = SceneTransformConfig::UpAxis;
  switch (u) {
    case U::kZ:
      return "z";
    case U::kY:
      return "y";
    case U::kX:
      return "x";
    case U::kNegY:
      return "-y";
    case U::kNegZ:
      return "-z";
    default:
      return "-x";
  }
}

std::string transformYaml(const SceneTransformConfig& t) {
  std::ostringstream s;
  s << "scene:\n  transform:\n    scale: " << num(t.scale, 6)
    << "\n    up_axis: " << upAxisName(t.up_axis) << "\n    rpy_deg: " << vec(t.rpy_deg, 2)
    << "\n    translation: " << vec(t.translation, 3) << "\n";
  return s.str();
}

// The scene as loaded: sizes, colour source, temperatures (and an RGB scan read as them).
void measureLoaded(const Scene& scene, const std::string& mesh_file, SceneReport& r) {
  r.bounds_min = scene.boundsMin();
  r.bounds_max = scene.boundsMax();
  r.colour_source = colourSourceOf(mesh_file);
  colladaNotes(mesh_file, r.notes);
  const TriangleMesh& m = scene.mesh();
  r.triangles = m.numTriangles();
  r.vertices = m.numVertices();
  r.bounds_min = scene.boundsMin();
  r.bounds_max = scene.boundsMax();
  // Temperatures: the whole scene, and the file's own vertices (those of no source triangle).
  std::vector<char> file_vertex(m.numVertices(), 0);
  for (std::size_t t = 0; t < m.numTriangles(); ++t)
    if (m.source.empty() || m.source[t] < 0)
      for (int k = 0; k < 3; ++k) file_vertex[m.indices[3 * t + k]] = 1;
  r.temperature_min = r.file_temperature_min = 1e300;
  r.temperature_max = r.file_temperature_max = -1e300;
  for (std::size_t v = 0; v < m.numVertices(); ++v) {
    r.temperature_min = std::min<double>(r.temperature_min, m.temperature[v]);
    r.temperature_max = std::max<double>(r.temperature_max, m.temperature[v]);
    if (file_vertex[v]) {
      r.file_temperature_min = std::min<double>(r.file_temperature_min, m.temperature[v]);
      r.file_temperature_max = std::max<double>(r.file_temperature_max, m.temperature[v]);
    }
  }
  if (r.use_colour && r.colour_source != "none" && r.colour_source.rfind("unknown", 0) != 0) {
    // An RGB scan read as temperature: a photo's red channel spreads over the whole byte, so
    // a good part of the surfaces would be hotter than 60 degC (no room is) or below -10.
    std::size_t implausible = 0, counted = 0;
    for (std::size_t v = 0; v < m.numVertices(); ++v) {
      if (!file_vertex[v]) continue;
      ++counted;
      implausible += m.temperature[v] > 60.0f || m.temperature[v] < -10.0f;
    }
    if (counted > 0 && implausible > 0.05 * counted)
      r.notes.push_back("the colours look like an RGB scan: read as temperature, " +
                        num(100.0 * implausible / counted, 0) +
                        " % of the vertices are above 60 or below -10 "
                        "degC (range " +
                        num(r.file_temperature_min, 1) + " .. " + num(r.file_temperature_max, 1) +
                        "); set scene.temperature.use_colour: false and add heat sources");
  }
  r.file_triangles = 0;
  for (std::size_t t = 0; t < m.numTriangles(); ++t)
    r.file_triangles += m.source.empty() || m.source[t] < 0;
}

// The dominant plane normals, the up axis, the floor and the units, from the file's triangles
// (inserted people left out), in the config's frame.
void measureOrientation(const TriangleMesh& m, const std::string& mesh_file, SceneReport& r) {
  // Orientation from the file's triangles (inserted people left out).
  const std::vector<Tri> tris = fileTriangles(m);
  if (tris.empty()) throw SceneError(mesh_file + ": no triangles with an area");
  r.axes[0] = dominantNormal(tris, [](const Vec3&) { return true; });
  const Vec3 a1 = r.axes[0].normal;
  const double sin8 = std::sin(8.0 * kDegToRad);
  r.axes[1] = dominantNormal(tris, [&](const Vec3& n) { return std::abs(n.dot(a1)) < sin8; });
  Vec3 a2 = r.axes[1].normal - r.axes[1].normal.dot(a1) * a1;
  if (a2.norm() < 0.5) a2 = a1.unitOrthogonal();
  r.axes[1].normal = a2.normalized();
  r.axes[2].normal = a1.cross(r.axes[1].normal).normalized();
  {
    double on = 0, total = 0;
    for (const Tri& t : tris) {
      total += t.area;
      on += std::abs(t.n.dot(r.axes[2].normal)) >= kPlaneCos ? t.area : 0.0;
    }
    r.axes[2].area_share = on / total;
  }
  // Snap the axes to the config's coordinate axes when within 1 degree.
  const std::array<PlaneAxis, 3> raw_axes = r.axes;
  for (PlaneAxis& a : r.axes) {
    a.normal = snapToAxis(a.normal, 1.0);
    int k = 0;
    a.normal.cwiseAbs().maxCoeff(&k);
    if (a.normal[k] < 0) a.normal = -a.normal;  // shown as +x rather than -x: a plane has no side
  }
  const UpEstimate up = estimateUp(tris, r.axes);
  r.up = up.up;
  snapToAxis(raw_axes[up.axis].normal, 0.0, &r.tilt_deg);
  r.up_name = axisName(r.up);
  r.floor_height = up.floor;
  r.height = up.top - up.floor;
  r.notes.push_back("up axis: " + up.why);
  judgeUnits(r.height, r.unit_factor, r.units);
  double plane_share = 0;
  for (const PlaneAxis& a : r.axes) plane_share += a.area_share;
  if (plane_share < 0.4)
    r.notes.push_back("few planar surfaces (" + num(100 * plane_share, 0) +
                      " % of the area on the three plane orientations): the up axis is a weak "
                      "guess; check side.png");
}

// The transform that makes the scene z-up with the floor at 0, in metres, from the config's.
void suggestTransform(const SceneTransformConfig& old, SceneReport& r) {
  // The corrected frame: rows h1, h2, up. When the up axis changes, the frame is new anyway:
  // h1 is the horizontal plane axis (either sign, either of the two) that needs the least
  // turn from the file's own axes, so that walls run along x and y. When it is already +z,
  // h1 stays the config's x (a turn about z would move every configured position).
  const double k = r.unit_factor;
  const Mat3 R_old = old.matrix().linear() / old.scale;
  const auto frame = [&](const Vec3& h) {
    Mat3 R;
    R.row(0) = h.transpose();
    R.row(1) = r.up.cross(h).transpose();
    R.row(2) = r.up.transpose();
    return R;
  };
  std::vector<Vec3> horizontal;
  for (const PlaneAxis& a : r.axes) {
    if (std::abs(a.normal.dot(r.up)) > 0.5) continue;
    const Vec3 h = snapToAxis((a.normal - a.normal.dot(r.up) * r.up).normalized(), 1.0);
    horizontal.push_back(h);
    horizontal.push_back(-h);
  }
  if (horizontal.empty()) horizontal.push_back(r.up.unitOrthogonal());
  Vec3 h1 = horizontal.front();
  double least = 1e300;
  for (const Vec3& h : horizontal) {
    SceneTransformConfig c;
    decomposeRotation(frame(h) * R_old, c);
    if (c.rpy_deg.norm() < least - 1e-9) least = c.rpy_deg.norm(), h1 = h;
  }
  if (r.up == Vec3::UnitZ()) {
    Vec3 wall = h1;
    for (const Vec3& h : horizontal)
      if (h.x() > wall.x()) wall = h;
    if (wall != Vec3::UnitX()) {
      const double yaw = std::atan2(wall.y(), wall.x()) / kDegToRad;
      r.notes.push_back("the walls stand at " + num(yaw, 2) + " deg about z; rpy_deg: [0, 0, " +
                        num(-yaw, 2) +
                        "] would align them with x and y (configured positions would need to "
                        "turn with them)");
    }
    h1 = Vec3::UnitX();
  }
  const Mat3 R_fix = frame(h1);
  r.suggested = old;
  r.suggested.scale = old.scale * k;
  decomposeRotation(R_fix * R_old, r.suggested);
  // Translation: with the rotation and scale kept, only the floor moves; otherwise the old
  // translation was meant for another frame, so the floor alone sets it (x, y left at 0).
  const bool same_frame = (R_fix - Mat3::Identity()).norm() < 1e-9 && k == 1.0;
  Vec3 t = same_frame ? Vec3(old.translation - Vec3(0, 0, r.floor_height))
                      : Vec3(0, 0, -k * (r.floor_height - r.up.dot(old.translation)));
  for (int i = 0; i < 3; ++i) t[i] = std::round(t[i] * 1000.0) / 1000.0 + 0.0;
  r.suggested.translation = t;
  r.transform_ok =
      (R_fix - Mat3::Identity()).norm() < 1e-9 && k == 1.0 && std::abs(r.floor_height) <= 0.02;
  if (r.transform_ok) r.suggested = old;
}

// Free start poses at flight altitude and floor spots for people, in the corrected frame.
void suggestPoses(const Scene& scene, const Occupancy& occ, const ExperimentConfig& config,
                  const SceneReportOptions& opt, SceneReport& r) {
  r.flight_altitude = config.run.start_position.z();
  // Start poses at flight altitude: inside, with the clearance, on a 25 cm lattice.
  std::vector<SceneSpot> cand;
  for (double x = r.fixed_min.x(); x <= r.fixed_max.x(); x += 0.25) {
    for (double y = r.fixed_min.y(); y <= r.fixed_max.y(); y += 0.25) {
      const Vec3 p(x, y, r.flight_altitude);
      const double d = scene.distanceToSurface(p, 10.0);
      if (d < opt.clearance || !inside(scene, p)) continue;
      SceneSpot s;
      s.position = p;
      s.clearance = d;
      cand.push_back(s);
    }
  }
  r.start_poses = spread(cand, 1.5, opt.max_start_poses);
  for (SceneSpot& s : r.start_poses) s.yaw_deg = openHeading(scene, s.position);
  r.configured_start = config.run.start_position;
  r.configured_start_clearance = scene.distanceToSurface(config.run.start_position, 10.0);
  if (r.start_poses.empty())
    r.notes.push_back("no start pose at " + num(r.flight_altitude, 2) + " m has " +
                      num(opt.clearance, 2) +
                      " m clearance: lower --clearance or run.start_position.z");
  if (r.flight_altitude > r.height - opt.clearance)
    r.notes.push_back("the flight altitude (run.start_position.z = " + num(r.flight_altitude, 2) +
                      " m) is within the clearance of the top of the scene");
  r.standing_spots = floorSpots(scene, occ, Posture::kStanding, opt);
  r.lying_spots = floorSpots(scene, occ, Posture::kLying, opt);
}

// How much of each labelled source the thermal camera can see from anywhere the vehicle may
// fly: the share of the source's surface cells that the camera sees from some pose of a
// 0.25 m lattice in the altitude band (feasibility.z_min..z_max), inside the scene and at
// least the vehicle's collision radius plus safety margin from every surface, facing the
// cell (level body, the thermal camera's mount), within its range and field of view, with
// the first hit of a ray to the cell inside that cell. An estimate of the most a run's known
// share of the source (summary.json sources[].known_fraction) can reach (a finer lattice of
// poses could see a little more): a source below metrics.source_confidence_fraction cannot
// be "found".
void measureSourceVisibility(const Scene& scene, const Occupancy& occ,
                             const ExperimentConfig& config, SceneReport& r) {
  const std::vector<SourceInfo>& sources = scene.sources();
  if (sources.empty()) return;
  const double spacing = 0.25;
  const double clearance = config.vehicle.collision_radius + config.feasibility.safety_margin;
  const double z_lo = std::max(config.feasibility.z_min, r.fixed_min.z());
  const double z_hi = std::min(config.feasibility.z_max, r.fixed_max.z());
  std::vector<Vec3> poses;
  for (double z = z_lo; z <= z_hi + 1e-9; z += spacing)
    for (double y = r.fixed_min.y(); y <= r.fixed_max.y(); y += spacing)
      for (double x = r.fixed_min.x(); x <= r.fixed_max.x(); x += spacing) {
        const Vec3 p(x, y, z);
        if (scene.distanceToSurface(p, 2.0 * clearance) >= clearance && inside(scene, p))
          poses.push_back(p);
      }
  const ViewGain camera(ViewGainConfig{}, config.sensors.tof, config.sensors.thermal);
  const Isometry3 body_to_thermal = bodyToCamera(config.sensors.thermal);
  const double range = config.sensors.thermal.max_range;
  const double half = 0.5 * occ.g.resolution + 1e-6;
  // Rays to the cell's centre and to 8 points near its corners: a cell the surface only
  // crosses near an edge is seen by some pixel although the ray to its centre is blocked.
  const double q = 0.35 * occ.g.resolution;
  std::vector<Vec3> aims = {Vec3::Zero()};
  for (int k = 0; k < 8; ++k) aims.emplace_back(k & 1 ? q : -q, k & 2 ? q : -q, k & 4 ? q : -q);
  for (std::size_t s = 0; s < sources.size(); ++s) {
    SourceVisibility v;
    v.name = sources[s].name;
    v.kind = sources[s].kind;
    static const std::vector<std::int64_t> kNone;  // a source without triangles
    const std::vector<std::int64_t>& cells =
        s < occ.source_cells.size() ? occ.source_cells[s] : kNone;
    v.cells = static_cast<int>(cells.size());
    int seen = 0;
    for (const std::int64_t i : cells) {
      const Vec3 c = occ.g.center(occ.g.coords(i));
      bool visible = false;
      for (const Vec3& p : poses) {
        const Vec3 to = c - p;
        if (to.squaredNorm() > (range + 0.3) * (range + 0.3)) continue;
        const Isometry3 body = poseFromXyzYaw(p, std::atan2(to.y(), to.x()));
        if (!camera.inView(body, c, true)) continue;
        const Vec3 o = (body * body_to_thermal).translation();
        for (const Vec3& aim : aims) {
          const Vec3 target = c + aim;
          const double d = (target - o).norm();
          const RayHit h = scene.intersect(o, (target - o) / d, 0.0, d + 2.0 * half);
          if (h.hit && ((h.point - c).cwiseAbs().array() <= half).all()) {
            visible = true;
            break;
          }
        }
        if (visible) break;
      }
      seen += visible;
    }
    v.visible_fraction = cells.empty() ? 0.0 : static_cast<double>(seen) / cells.size();
    r.sources.push_back(v);
    if (!cells.empty() && v.visible_fraction < config.metrics.source_confidence_fraction)
      r.notes.push_back(
          v.name + ": the thermal camera can see " + num(100.0 * v.visible_fraction, 0) +
          " % of its cells from the flight band (" + num(z_lo, 2) + ".." + num(z_hi, 2) +
          " m), less than "
          "metrics.source_confidence_fraction: no run can find it");
  }
}

}  // namespace

SceneReport analyseScene(const ExperimentConfig& config, const SceneReportOptions& opt,
                         const std::string& out_dir) {
  SceneReport r;
  r.mesh = config.scene.mesh;
  r.use_colour = config.scene.temperature.use_colour;
  r.clearance = opt.clearance;
  const Scene scene = loadScene(config.scene, ".", &r.warnings);
  measureLoaded(scene, config.scene.mesh, r);
  measureOrientation(scene.mesh(), config.scene.mesh, r);
  suggestTransform(config.scene.transform, r);

  // Measure in the corrected frame (the config's own when it is right).
  ExperimentConfig fixed = config;
  fixed.scene.transform = r.suggested;
  std::vector<std::string> ignored;
  std::optional<Scene> reloaded;
  if (!r.transform_ok) reloaded.emplace(loadScene(fixed.scene, ".", &ignored));
  const Scene& fixed_scene = reloaded ? *reloaded : scene;
  r.fixed_min = fixed_scene.boundsMin();
  r.fixed_max = fixed_scene.boundsMax();
  r.height *= r.unit_factor;
  const Occupancy occ = voxelize(fixed_scene, opt.cell);

  suggestPoses(fixed_scene, occ, config, opt, r);
  measureSourceVisibility(fixed_scene, occ, config, r);

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw OutputError(out_dir + ": cannot create the folder (" + ec.message() + ")");
  r.images = drawViews(r, fixed_scene, occ, out_dir);
  writeFileAtomic(out_dir + "/scene.json", sceneReportJson(r) + "\n");
  r.images.push_back(out_dir + "/scene.json");
  return r;
}

std::string sceneReportJson(const SceneReport& r) {
  nlohmann::json j;
  j["mesh"] = r.mesh;
  j["triangles"] = r.triangles;
  j["file_triangles"] = r.file_triangles;
  j["vertices"] = r.vertices;
  j["bounds_min"] = j3(r.bounds_min);
  j["bounds_max"] = j3(r.bounds_max);
  j["colour_source"] = r.colour_source;
  j["use_colour"] = r.use_colour;
  j["temperature_range"] = {r.temperature_min, r.temperature_max};
  j["file_temperature_range"] = {r.file_temperature_min, r.file_temperature_max};
  nlohmann::json axes = nlohmann::json::array();
  for (const PlaneAxis& a : r.axes)
    axes.push_back({{"normal", j3(a.normal)}, {"area_share", a.area_share}});
  j["plane_axes"] = axes;
  j["up"] = j3(r.up);
  j["up_name"] = r.up_name;
  j["tilt_deg"] = r.tilt_deg;
  j["floor_height"] = r.floor_height;
  j["height"] = r.height;
  j["unit_factor"] = r.unit_factor;
  j["units"] = r.units;
  j["transform_ok"] = r.transform_ok;
  j["suggested_transform"] = {{"scale", r.suggested.scale},
                              {"up_axis", upAxisName(r.suggested.up_axis)},
                              {"rpy_deg", j3(r.suggested.rpy_deg)},
                              {"translation", j3(r.suggested.translation)}};
  j["corrected_bounds_min"] = j3(r.fixed_min);
  j["corrected_bounds_max"] = j3(r.fixed_max);
  j["flight_altitude"] = r.flight_altitude;
  j["clearance"] = r.clearance;
  j["configured_start"] = j3(r.configured_start);
  j["configured_start_clearance"] = r.configured_start_clearance;
  j["start_poses"] = spotsJson(r.start_poses);
  j["standing_person_spots"] = spotsJson(r.standing_spots);
  j["lying_person_spots"] = spotsJson(r.lying_spots);
  nlohmann::json sources = nlohmann::json::array();
  for (const SourceVisibility& v : r.sources)
    sources.push_back({{"name", v.name},
                       {"kind", v.kind},
                       {"cells", v.cells},
                       {"visible_fraction", v.visible_fraction}});
  j["sources"] = sources;
  j["warnings"] = r.warnings;
  j["notes"] = r.notes;
  j["files"] = r.images;
  return j.dump(2);
}

std::string formatSceneReport(const SceneReport& r) {
  std::ostringstream s;
  s << "scene " << r.mesh << "\n";
  s << "  triangles     " << r.triangles << " (" << r.file_triangles << " from the file), "
    << r.vertices << " vertices\n";
  s << "  bounds        " << vec(r.bounds_min) << " .. " << vec(r.bounds_max)
    << " m (config transform)\n";
  s << "  colour        " << r.colour_source
    << (r.use_colour ? "" : " (ignored: scene.temperature.use_colour is false)") << "\n";
  s << "  temperature   " << num(r.temperature_min, 1) << " .. " << num(r.temperature_max, 1)
    << " degC (the file's part " << num(r.file_temperature_min, 1) << " .. "
    << num(r.file_temperature_max, 1) << ")\n";
  s << "  planes        ";
  for (const PlaneAxis& a : r.axes)
    s << axisName(a.normal) << " " << num(100 * a.area_share, 0) << "%  ";
  s << "(normals, share of area)\n";
  s << "  up            " << r.up_name << " (" << num(r.tilt_deg, 2) << " deg off the nearest axis)"
    << ", floor at " << num(r.floor_height, 3) << " along it, " << num(r.height, 2)
    << " m floor to top\n";
  s << "  units         " << r.units << "\n";
  if (r.transform_ok) {
    s << "  transform     ok: z up, floor at 0 (within 2 cm), metres\n";
  } else {
    s << "  transform     change it to (z up, floor at 0, metres):\n";
    std::istringstream y(transformYaml(r.suggested));
    for (std::string line; std::getline(y, line);) s << "                  " << line << "\n";
  }
  s << "  frame below   " << (r.transform_ok ? "the config's" : "the suggested transform's")
    << ", bounds " << vec(r.fixed_min) << " .. " << vec(r.fixed_max) << "\n";
  s << "  configured    run.start_position " << vec(r.configured_start) << ": clearance "
    << num(r.configured_start_clearance, 2) << " m"
    << (r.configured_start_clearance < r.clearance ? "  (less than " + num(r.clearance, 2) + " m)"
                                                   : "")
    << "\n";
  s << "  start poses   at " << num(r.flight_altitude, 2)
    << " m, clearance >= " << num(r.clearance, 2)
    << " m (run.start_position, run.start_yaw_deg):\n";
  for (const SceneSpot& p : r.start_poses)
    s << "                  " << vec(p.position) << " yaw " << num(p.yaw_deg, 0) << "  clearance "
      << num(p.clearance, 2) << " m\n";
  s << "  standing spots";
  for (const SceneSpot& p : r.standing_spots)
    s << "  " << vec(p.position) << " yaw " << num(p.yaw_deg, 0);
  s << (r.standing_spots.empty() ? "  none\n" : "\n");
  s << "  lying spots   ";
  for (const SceneSpot& p : r.lying_spots)
    s << "  " << vec(p.position) << " yaw " << num(p.yaw_deg, 0);
  s << (r.lying_spots.empty() ? "  none\n" : "\n");
  if (!r.sources.empty()) {
    s << "  sources       share of the cells the thermal camera can see from the flight band:\n";
    for (const SourceVisibility& v : r.sources)
      s << "                  " << v.name << " (" << v.kind << ", " << v.cells
        << " cells): " << num(100.0 * v.visible_fraction, 0) << " %\n";
  }
  for (const std::string& w : r.warnings) s << "  warning: " << w << "\n";
  for (const std::string& n : r.notes) s << "  note: " << n << "\n";
  s << "  wrote        ";
  for (const std::string& f : r.images) s << " " << f;
  s << "\n  top.png: floor light grey, obstacles dark grey, at flight altitude +-0.3 m black,\n"
       "  heat sources red, start poses blue (ring = clearance), standing spots green, lying\n"
       "  spots orange; grid lines every metre (darker through 0), labelled in metres\n";
  return s.str();
}

}  // namespace mmx
