#include "mmx/scene/cave.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "mmx/scene/furniture.hpp"

namespace mmx {
namespace {

using furniture::at;
using furniture::label;
using Vec2 = Eigen::Vector2d;

// Integer hashing only (splitmix64), no std distributions: the same numbers everywhere.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
// Uniform in [0, 1) from a seed and up to three integers.
double uniform(std::uint64_t seed, std::int64_t a, std::int64_t b = 0, std::int64_t c = 0) {
  std::uint64_t h =
      mix(seed ^
          mix(static_cast<std::uint64_t>(a) ^
              mix(static_cast<std::uint64_t>(b) ^ mix(static_cast<std::uint64_t>(c) + 0x51ull))));
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

// Smooth value noise in [-1, 1] over the plane, lattice spacing 1.
double noise2(std::uint64_t seed, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * (3.0 - 2.0 * tx), sy = ty * ty * (3.0 - 2.0 * ty);
  auto v = [&](std::int64_t i, std::int64_t j) { return 2.0 * uniform(seed, i, j, 7) - 1.0; };
  const double a = v(ix, iy) + sx * (v(ix + 1, iy) - v(ix, iy));
  const double b = v(ix, iy + 1) + sx * (v(ix + 1, iy + 1) - v(ix, iy + 1));
  return a + sy * (b - a);
}

struct Segment {
  Vec2 a, b;
  double half_width;
};

double distanceToSegment(const Vec2& p, const Segment& s) {
  const Vec2 d = s.b - s.a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - s.a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (p - (s.a + t * d)).norm();
}

// The cave's plan and its fields (see cave.hpp).
class CaveField {
 public:
  explicit CaveField(const CaveParams& p) : p_(p) {
    const int nx = p.junctions_x, ny = p.junctions_y;  // checked by validate()
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        junctions_.push_back(
            Vec2(p.spacing * (i + 0.5) + p.jitter * (2 * uniform(p.seed, i, j, 1) - 1),
                 p.spacing * (j + 0.5) + p.jitter * (2 * uniform(p.seed, i, j, 2) - 1)));
    // The grid's edges with random weights; Kruskal's spanning tree, then the lightest
    // `extra_loops` of the rest as loops.
    struct Edge {
      int a, b;
      double w;
    };
    std::vector<Edge> edges;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int k = j * nx + i;
        if (i + 1 < nx) edges.push_back({k, k + 1, uniform(p.seed, k, 0, 3)});
        if (j + 1 < ny) edges.push_back({k, k + nx, uniform(p.seed, k, 1, 3)});
      }
    std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
      return x.w < y.w || (x.w == y.w && (x.a < y.a || (x.a == y.a && x.b < y.b)));
    });
    std::vector<int> root(junctions_.size());
    std::iota(root.begin(), root.end(), 0);
    auto find = [&](int x) {
      while (root[static_cast<size_t>(x)] != x)
        x = root[static_cast<size_t>(x)] = root[static_cast<size_t>(root[static_cast<size_t>(x)])];
      return x;
    };
    std::vector<Edge> tunnels, rest;
    for (const Edge& e : edges) {
      const int ra = find(e.a), rb = find(e.b);
      if (ra != rb) {
        root[static_cast<size_t>(ra)] = rb;
        tunnels.push_back(e);
      } else {
        rest.push_back(e);
      }
    }
    for (int k = 0; k < p.extra_loops && k < static_cast<int>(rest.size()); ++k)
      tunnels.push_back(rest[static_cast<size_t>(k)]);
    // Each tunnel bends once: its midpoint displaced across it by up to 0.2 of its length.
    for (size_t t = 0; t < tunnels.size(); ++t) {
      const Vec2 a = junctions_[static_cast<size_t>(tunnels[t].a)];
      const Vec2 b = junctions_[static_cast<size_t>(tunnels[t].b)];
      const Vec2 d = b - a;
      const Vec2 across(-d.y(), d.x());
      const Vec2 m =
          0.5 * (a + b) + across * (0.4 * uniform(p.seed, static_cast<int>(t), 0, 4) - 0.2);
      const double hw = p.half_width_min + (p.half_width_max - p.half_width_min) *
                                               uniform(p.seed, static_cast<int>(t), 0, 5);
      segments_.push_back({a, m, hw});
      segments_.push_back({m, b, hw});
    }
    // Chambers: the first junction (the start) and about a third of the others.
    for (size_t k = 0; k < junctions_.size(); ++k)
      if (k == 0 || uniform(p.seed, static_cast<int>(k), 0, 6) < 0.33)
        segments_.push_back({junctions_[k], junctions_[k], 1.7 * p.half_width_max});
  }

  const std::vector<Vec2>& junctions() const { return junctions_; }
  const std::vector<Segment>& segments() const { return segments_; }

  // u: distance to the nearest tunnel axis over its half-width, roughened (walls vary by
  // ~8 % of the half-width over ~1 m).
  double u(const Vec2& q) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Segment& s : segments_)
      best = std::min(best, distanceToSegment(q, s) / s.half_width);
    return best * (1.0 + 0.08 * noise2(p_.seed ^ 0x11, q.x() / 1.1, q.y() / 1.1));
  }
  double floor(const Vec2& q) const {
    return 0.12 * noise2(p_.seed ^ 0x22, q.x() / 3.5, q.y() / 3.5);
  }
  double crown(const Vec2& q) const {
    return p_.crown_min + (p_.crown_max - p_.crown_min) *
                              (0.5 + 0.5 * noise2(p_.seed ^ 0x33, q.x() / 9.0, q.y() / 9.0));
  }
  // Free space below 0 (cave.hpp).
  static double value(double z, double u, double floor, double crown) {
    const double u3 = u * u * u;
    return std::max(floor - z, z - floor - crown * (1.0 - u3 * u3));
  }
  double value(const Vec3& x) const {
    const Vec2 q(x.x(), x.y());
    return value(x.z(), u(q), floor(q), crown(q));
  }
  float temperature(const Vec3& x) const {
    // Rock 10-14 degC: a slow field over the plane, finer variation, cooler near the floor.
    const double t = 12.0 + 1.2 * noise2(p_.seed ^ 0x44, x.x() / 12.0, x.y() / 12.0) +
                     0.35 * noise2(p_.seed ^ 0x55, x.x() / 2.0, x.y() / 2.0) +
                     0.3 * (std::clamp(x.z(), 0.0, 3.0) - 1.5) / 1.5;
    return static_cast<float>(t);
  }

 private:
  CaveParams p_;
  std::vector<Vec2> junctions_;
  std::vector<Segment> segments_;
};

// Every parameter finite and in range, and the meshing grid within kMaxGridPoints (its field
// is a float per point: 2.4 GB at the cap, and the edge keys below need < 2^32 points).
constexpr double kMaxGridPoints = 6.0e8;
constexpr double kGridMargin = 2.0;  // around the junctions' grid (m); its faces are rock

// The meshing grid: its lower corner and its side lengths (m), points = ceil(length / cell) + 1
// per axis (from the floor's lowest to above the highest crown).
Vec3 gridOrigin() { return Vec3(-kGridMargin, -kGridMargin, -0.6); }
Vec3 gridLengths(const CaveParams& p) {
  return Vec3(p.spacing * p.junctions_x + 2 * kGridMargin,
              p.spacing * p.junctions_y + 2 * kGridMargin, p.crown_max + 1.3);
}

void validate(const CaveParams& p) {
  auto finite = [](double v) { return std::isfinite(v); };
  // The meshing grid is dense over the footprint: below 5 cm it needs gigabytes, and a cell
  // wider than the narrowest tunnel loses tunnels.
  if (!(p.cell >= 0.05 && p.cell <= 0.5))
    throw std::invalid_argument("cave: meshing grid (--max-edge) " + std::to_string(p.cell) +
                                " m: expected 0.05 to 0.5 m");
  if (p.junctions_x < 1 || p.junctions_y < 1 || p.junctions_x > 64 || p.junctions_y > 64 ||
      p.junctions_x * p.junctions_y < 2 || !finite(p.spacing) || !(p.spacing > 0.0) ||
      !finite(p.jitter) || p.jitter < 0.0 || p.jitter > 0.3 * p.spacing || p.extra_loops < 0 ||
      !finite(p.half_width_min) || !(p.half_width_min > 0.0) || !finite(p.half_width_max) ||
      p.half_width_max < p.half_width_min || 1.7 * p.half_width_max > 0.5 * p.spacing ||
      !finite(p.crown_min) || !(p.crown_min > 0.0) || !finite(p.crown_max) ||
      p.crown_max < p.crown_min || p.crown_max > 20.0)
    throw std::invalid_argument(
        "cave: inconsistent parameters (1-64 junctions a side, at least two; jitter <= 0.3 of "
        "the spacing; chambers (1.7 x half_width_max) within half the spacing; 0 < crown_min <= "
        "crown_max <= 20 m)");
  const Vec3 n = (gridLengths(p) / p.cell).array().ceil() + 1.0;
  const double points = n.x() * n.y() * n.z();
  if (points > kMaxGridPoints)
    throw std::invalid_argument("cave: " + std::to_string(points) +
                                " meshing grid points (at most 6e8): a coarser --max-edge or "
                                "fewer junctions");
}

// Marching tetrahedra over the grid (each cube split into the six tetrahedra around its
// main diagonal, the same split in every cube, so neighbouring faces match); the vertex
// on a sign-changing grid edge is shared by every triangle that uses it.
TriangleMesh marchTetrahedra(const CaveField& field, const CaveParams& p) {
  const double h = p.cell;
  const Vec3 origin = gridOrigin();
  const Vec3 lengths = gridLengths(p);
  const int nx = static_cast<int>(std::ceil(lengths.x() / h)) + 1;
  const int ny = static_cast<int>(std::ceil(lengths.y() / h)) + 1;
  const int nz = static_cast<int>(std::ceil(lengths.z() / h)) + 1;
  auto index = [&](int i, int j, int k) {
    return (static_cast<std::int64_t>(k) * ny + j) * nx + i;
  };
  auto point = [&](int i, int j, int k) -> Vec3 { return origin + Vec3(i * h, j * h, k * h); };
  // The field on the grid, by columns: u, floor and crown once per column. Far from every
  // tunnel (u > 1.3) the column is rock throughout (1.0 stands for its value: it shifts the
  // vertices of such an edge a little, never the surface's closure). Values near zero are
  // pushed off it, so that no triangle collapses onto a grid point.
  std::vector<float> F(static_cast<size_t>(nx) * ny * nz, 1.0f);
  const float eps = static_cast<float>(1e-3 * h);
#pragma omp parallel for schedule(dynamic, 4)
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Vec3 c = point(i, j, 0);
      const Vec2 q(c.x(), c.y());
      const double u = field.u(q);
      if (u > 1.3) continue;
      const double f = field.floor(q), cr = field.crown(q);
      for (int k = 0; k < nz; ++k) {
        float v = static_cast<float>(CaveField::value(point(i, j, k).z(), u, f, cr));
        if (std::abs(v) < eps) v = v < 0 ? -eps : eps;
        // The grid's faces are rock whatever the parameters: the surface stays closed where a
        // chamber would reach past the margin (it is flattened there instead).
        if (i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1)
          v = std::max(v, eps);
        F[static_cast<size_t>(index(i, j, k))] = v;
      }
    }

  TriangleMesh mesh;
  std::unordered_map<std::uint64_t, std::uint32_t> edge_vertex;
  std::vector<Vec3> exact;  // the vertices before rounding to float: the facing is decided on them
  auto edgePoint = [&](std::int64_t a, const Vec3& pa, std::int64_t b, const Vec3& pb) {
    const std::int64_t lo = std::min(a, b), hi = std::max(a, b);
    const std::uint64_t key = static_cast<std::uint64_t>(lo) << 32 | static_cast<std::uint64_t>(hi);
    const auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    const double fa = F[static_cast<size_t>(a)], fb = F[static_cast<size_t>(b)];
    const Vec3 x = pa + (fa / (fa - fb)) * (pb - pa);
    const float t = field.temperature(x);
    exact.push_back(x);
    mesh.vertices.push_back(x.cast<float>());
    mesh.temperature.push_back(t);
    // Red: the temperature (the paper's convention); green and blue: a grey by height.
    const auto grey = static_cast<std::uint8_t>(std::clamp(110.0 + 25.0 * x.z(), 90.0, 200.0));
    mesh.rgb.push_back({static_cast<std::uint8_t>(std::lround(std::clamp(t, 0.0f, 255.0f))), grey,
                        static_cast<std::uint8_t>(grey - 10)});
    const auto id = static_cast<std::uint32_t>(mesh.vertices.size() - 1);
    edge_vertex.emplace(key, id);
    return id;
  };
  auto triangle = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, const Vec3& to_free) {
    // Every triangle is kept, slivers too (a vertex close to a grid point): dropping one
    // would open the surface. Faced towards the free side of its tetrahedron.
    const Vec3 n = (exact[b] - exact[a]).cross(exact[c] - exact[a]);
    if (n.dot(to_free) < 0.0) std::swap(b, c);
    mesh.indices.insert(mesh.indices.end(), {a, b, c});
    mesh.source.push_back(-1);
  };
  // Corner c of a cube: offset (c & 1, c >> 1 & 1, c >> 2 & 1); the six tetrahedra are the
  // monotone paths from corner 0 to corner 7.
  static constexpr int kTets[6][4] = {{0, 1, 3, 7}, {0, 2, 3, 7}, {0, 2, 6, 7},
                                      {0, 4, 6, 7}, {0, 4, 5, 7}, {0, 1, 5, 7}};
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        std::array<std::int64_t, 8> id;
        std::array<Vec3, 8> pos;
        int n_free = 0;
        for (int c = 0; c < 8; ++c) {
          const int di = c & 1, dj = c >> 1 & 1, dk = c >> 2 & 1;
          id[static_cast<size_t>(c)] = index(i + di, j + dj, k + dk);
          n_free += F[static_cast<size_t>(id[static_cast<size_t>(c)])] < 0.0f;
        }
        if (n_free == 0 || n_free == 8) continue;
        for (int c = 0; c < 8; ++c)
          pos[static_cast<size_t>(c)] = point(i + (c & 1), j + (c >> 1 & 1), k + (c >> 2 & 1));
        for (const auto& tet : kTets) {
          int in[4], out[4], n_in = 0, n_out = 0;
          for (int v : tet) {
            if (F[static_cast<size_t>(id[static_cast<size_t>(v)])] < 0.0f)
              in[n_in++] = v;
            else
              out[n_out++] = v;
          }
          if (n_in == 0 || n_out == 0) continue;
          auto P = [&](int v) { return pos[static_cast<size_t>(v)]; };
          auto E = [&](int a, int b) {
            return edgePoint(id[static_cast<size_t>(a)], P(a), id[static_cast<size_t>(b)], P(b));
          };
          Vec3 c_in = Vec3::Zero(), c_out = Vec3::Zero();
          for (int q = 0; q < n_in; ++q) c_in += P(in[q]) / n_in;
          for (int q = 0; q < n_out; ++q) c_out += P(out[q]) / n_out;
          const Vec3 to_free = c_in - c_out;
          if (n_in == 1 || n_out == 1) {
            const int lone = n_in == 1 ? in[0] : out[0];
            const int* others = n_in == 1 ? out : in;
            // Named, in this order: E creates vertices, and the order of a call's arguments
            // is unspecified (GCC and Clang differ); this is the order of the pinned cave.
            const std::uint32_t e2 = E(lone, others[2]);
            const std::uint32_t e1 = E(lone, others[1]);
            const std::uint32_t e0 = E(lone, others[0]);
            triangle(e0, e1, e2, to_free);
          } else {
            const std::uint32_t ac = E(in[0], out[0]), ad = E(in[0], out[1]), bd = E(in[1], out[1]),
                                bc = E(in[1], out[0]);
            triangle(ac, ad, bd, to_free);
            triangle(ac, bd, bc, to_free);
          }
        }
      }
  return mesh;
}

}  // namespace

OfficeScene makeCave(const CaveParams& params) {
  validate(params);
  const CaveField field(params);
  OfficeScene out;
  out.mesh = marchTetrahedra(field, params);

  // People and machines: at tunnel midpoints (the bend of a tunnel, chosen by the seed),
  // off the axis towards a wall, oriented along the tunnel; moved towards the axis until
  // their footprint and height are clear of the rock.
  struct Placed {
    const char* name;
    const char* kind;
    Posture posture;
    HeatSourceConfig::Shape shape;
    double side;  // share of the half-width off the axis
    float skin, clothed;
  };
  using Shape = HeatSourceConfig::Shape;
  const std::vector<Placed> placed = {
      {"standing_person_a", "person", Posture::kStanding, Shape::kPersonStanding, 0.55, 36.0f,
       31.0f},
      {"lying_person_b", "person", Posture::kLying, Shape::kPersonLying, 0.5, 35.0f, 30.0f},
      {"seated_person_c", "person", Posture::kSitting, Shape::kPersonSitting, 0.6, 36.0f, 31.0f},
      {"standing_person_d", "person", Posture::kStanding, Shape::kPersonStanding, 0.5, 36.0f,
       31.0f},
      {"lying_person_e", "person", Posture::kLying, Shape::kPersonLying, 0.45, 35.0f, 30.0f},
      {"generator_f", "machine", Posture::kStanding, Shape::kBox, 0.5, 45.0f, 45.0f},
  };
  const std::vector<Segment>& segs = field.segments();
  // Tunnel midpoints are the ends of the even segments (a tunnel = two segments); taken in
  // an order drawn from the seed, skipping the tunnels of the start junction.
  std::vector<int> tunnels;
  for (int t = 0; 2 * t + 1 < static_cast<int>(segs.size()); ++t)
    if (segs[static_cast<size_t>(2 * t)].a != segs[static_cast<size_t>(2 * t)].b &&
        (segs[static_cast<size_t>(2 * t)].a - field.junctions()[0]).norm() > 1e-9 &&
        (segs[static_cast<size_t>(2 * t + 1)].b - field.junctions()[0]).norm() > 1e-9)
      tunnels.push_back(t);
  std::stable_sort(tunnels.begin(), tunnels.end(), [&](int a, int b) {
    return uniform(params.seed, a, 0, 8) < uniform(params.seed, b, 0, 8);
  });
  // A body fits where every corner and centre of its parts is in the free space with 10 cm
  // to spare sideways and above, and the floor under it rises nowhere more than 3 cm above
  // its base (no part sunk into the rock).
  static const std::array<Vec3, 6> kProbe = {Vec3(0.1, 0, 0),  Vec3(-0.1, 0, 0), Vec3(0, 0.1, 0),
                                             Vec3(0, -0.1, 0), Vec3(0, 0, 0.1),  Vec3(0, 0, 0)};
  const auto fits = [&](const Vec3& base, double yaw, const std::vector<PartBox>& parts) {
    const Isometry3 T = poseFromXyzYaw(base, yaw);
    for (const PartBox& part : parts)
      for (int c = 0; c < 9; ++c) {
        const Vec3 corner =
            c == 8 ? part.center
                   : part.center + 0.5 * Vec3((c & 1) ? part.size.x() : -part.size.x(),
                                              (c & 2) ? part.size.y() : -part.size.y(),
                                              (c & 4) ? part.size.z() : -part.size.z());
        const Vec3 w = T * corner + Vec3(0, 0, 0.04);  // the soles 4 cm up: the floor is uneven
        if (field.floor(Vec2(w.x(), w.y())) > base.z() + 0.03) return false;  // sunk
        for (const Vec3& d : kProbe)
          if (field.value(w + d) >= 0.0) return false;
      }
    return true;
  };
  MeshBuilder b(0.1);
  b.setShade(255, 180);
  size_t next_tunnel = 0;
  for (size_t s = 0; s < placed.size(); ++s) {
    const Placed& pl = placed[s];
    const std::vector<PartBox> parts =
        pl.shape == Shape::kBox
            ? std::vector<PartBox>{{Vec3(0, 0, 0.45), Vec3(1.0, 0.7, 0.9), false}}
            : personParts(pl.posture);
    // The first tunnel left (in the seed's order) with a spot that fits: off the axis by
    // pl.side of the half-width towards a wall, or nearer the axis.
    bool placed_here = false;
    Vec3 base;
    double yaw = 0.0;
    for (; next_tunnel < tunnels.size() && !placed_here; ++next_tunnel) {
      const int t = tunnels[next_tunnel];
      const Segment& first = segs[static_cast<size_t>(2 * t)];
      const Segment& second = segs[static_cast<size_t>(2 * t + 1)];
      const Vec2 dir = (second.b - first.a).normalized();
      const Vec2 across(-dir.y(), dir.x());
      const double side_sign = uniform(params.seed, t, 0, 9) < 0.5 ? -1.0 : 1.0;
      yaw = std::atan2(dir.y(), dir.x());
      for (double share = pl.side; share >= 0.0 && !placed_here; share -= 0.05) {
        const Vec2 q = first.b + across * (side_sign * share * first.half_width);
        base = Vec3(q.x(), q.y(), field.floor(q));
        placed_here = fits(base, yaw, parts);
      }
    }
    if (!placed_here)
      throw std::invalid_argument(std::string("cave: no tunnel has room for ") + pl.name +
                                  " (more junctions or wider tunnels are needed)");
    const double yaw_deg = yaw * 180.0 / kPi;
    b.setSource(static_cast<int>(s));
    if (pl.shape == Shape::kBox) {
      const PartBox& box = parts.front();
      b.box(at(base.x(), base.y(), base.z() + box.center.z(), yaw_deg), box.size,
            constantTemperature(pl.skin));
      out.sources.push_back(label(pl.name, pl.kind, pl.shape, base + Vec3(0, 0, box.center.z()),
                                  yaw_deg, box.size, pl.skin, pl.clothed));
    } else {
      b.person(pl.posture, at(base.x(), base.y(), base.z(), yaw_deg), pl.skin, pl.clothed);
      out.sources.push_back(label(pl.name, pl.kind, pl.shape, base, yaw_deg, Vec3(0.5, 0.5, 0.5),
                                  pl.skin, pl.clothed));
    }
  }
  b.setSource(-1);
  out.mesh.append(b.take());
  return out;
}

Vec3 caveStart(const CaveParams& params) {
  validate(params);
  const CaveField field(params);
  const Vec2 q = field.junctions()[0];
  return Vec3(q.x(), q.y(), 1.2);
}

}  // namespace mmx
