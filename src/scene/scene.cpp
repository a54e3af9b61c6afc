#include "mmx/scene/scene.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace mmx {

namespace {

// Embree reports errors through this callback. Throwing here would unwind through C frames,
// so the message is kept and the owner checks rtcGetDeviceError after each step.
void embreeError(void* user, RTCError code, const char* message) {
  auto* last = static_cast<std::string*>(user);
  *last = std::string(message ? message : "") + " (code " + std::to_string(static_cast<int>(code)) +
          ")";
}

// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3f closestPointOnTriangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                                       const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const float denom = 1.0f / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

struct PointQueryData {
  const TriangleMesh* mesh;
  float best;
};

bool pointQueryCallback(RTCPointQueryFunctionArguments* args) {
  auto* data = static_cast<PointQueryData*>(args->userPtr);
  const TriangleMesh& m = *data->mesh;
  const std::uint32_t* tri = &m.indices[3 * static_cast<std::size_t>(args->primID)];
  const Eigen::Vector3f p(args->query->x, args->query->y, args->query->z);
  const Eigen::Vector3f q =
      closestPointOnTriangle(p, m.vertices[tri[0]], m.vertices[tri[1]], m.vertices[tri[2]]);
  const float d = (q - p).norm();
  if (d < data->best) {
    data->best = d;
    args->query->radius = d;  // shrink the search
    return true;
  }
  return false;
}

struct EllipsoidQueryData {
  const TriangleMesh* mesh;
  Eigen::Vector3f center;
  Eigen::Vector3f inv_axes;  // 1 / semi-axes: maps the ellipsoid onto the unit sphere
  bool touched;
};

bool ellipsoidQueryCallback(RTCPointQueryFunctionArguments* args) {
  auto* data = static_cast<EllipsoidQueryData*>(args->userPtr);
  if (data->touched) return false;
  const TriangleMesh& m = *data->mesh;
  const std::uint32_t* tri = &m.indices[3 * static_cast<std::size_t>(args->primID)];
  // In the scaled space the ellipsoid is the unit sphere at the origin.
  const auto scaled = [&](std::uint32_t i) {
    return Eigen::Vector3f((m.vertices[i] - data->center).cwiseProduct(data->inv_axes));
  };
  const Eigen::Vector3f q = closestPointOnTriangle(Eigen::Vector3f::Zero(), scaled(tri[0]),
                                                   scaled(tri[1]), scaled(tri[2]));
  if (q.squaredNorm() < 1.0f) {
    data->touched = true;
    args->query->radius = 0.0f;  // stop the search
    return true;
  }
  return false;
}

}  // namespace

/// RAII owner of the Embree device and scene.
struct Scene::Embree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::string last_error;
  [[noreturn]] void fail(const char* what) const {
    throw SceneError(std::string("Embree: ") + what +
                     " failed: " + (last_error.empty() ? "unknown error" : last_error));
  }
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

Scene::Scene(TriangleMesh mesh, std::vector<SourceInfo> sources)
    : mesh_(std::move(mesh)),
      sources_(std::move(sources)),
      bounds_(mesh_.bounds()),
      embree_(std::make_unique<Embree>()) {
  if (mesh_.numTriangles() == 0) throw SceneError("scene: the mesh has no triangles");
  if (mesh_.source.size() != mesh_.numTriangles()) mesh_.source.assign(mesh_.numTriangles(), -1);
  embree_->device = rtcNewDevice(nullptr);
  if (!embree_->device) throw SceneError("Embree: cannot create a device");
  rtcSetDeviceErrorFunction(embree_->device, embreeError, &embree_->last_error);
  embree_->scene = rtcNewScene(embree_->device);
  if (!embree_->scene) embree_->fail("rtcNewScene");
  rtcSetSceneBuildQuality(embree_->scene, RTC_BUILD_QUALITY_HIGH);
  rtcSetSceneFlags(embree_->scene, RTC_SCENE_FLAG_ROBUST);

  RTCGeometry geom = rtcNewGeometry(embree_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  if (!geom) embree_->fail("rtcNewGeometry");
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh_.numVertices()));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                            RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                            mesh_.numTriangles()));
  if (!vb || !ib) {
    rtcReleaseGeometry(geom);
    embree_->fail("rtcSetNewGeometryBuffer");
  }
  for (std::size_t i = 0; i < mesh_.numVertices(); ++i) {
    vb[3 * i + 0] = mesh_.vertices[i].x();
    vb[3 * i + 1] = mesh_.vertices[i].y();
    vb[3 * i + 2] = mesh_.vertices[i].z();
  }
  std::copy(mesh_.indices.begin(), mesh_.indices.end(), ib);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(embree_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(embree_->scene);
  if (rtcGetDeviceError(embree_->device) != RTC_ERROR_NONE) embree_->fail("building the BVH");
}

Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

namespace {

void initRay(RTCRayHit& rh, const Vec3& o, const Vec3& d, double t_min, double t_max) {
  rh.ray.org_x = static_cast<float>(o.x());
  rh.ray.org_y = static_cast<float>(o.y());
  rh.ray.org_z = static_cast<float>(o.z());
  rh.ray.dir_x = static_cast<float>(d.x());
  rh.ray.dir_y = static_cast<float>(d.y());
  rh.ray.dir_z = static_cast<float>(d.z());
  rh.ray.tnear = static_cast<float>(t_min);
  rh.ray.tfar = static_cast<float>(t_max);
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

// eq.: barycentric interpolation T = (1 - u - v) T0 + u T1 + v T2 (Embree's u, v).
inline float interpolateTemperature(const TriangleMesh& m, unsigned prim, float u, float v) {
  const std::uint32_t* tri = &m.indices[3 * static_cast<std::size_t>(prim)];
  return (1.0f - u - v) * m.temperature[tri[0]] + u * m.temperature[tri[1]] +
         v * m.temperature[tri[2]];
}

}  // namespace

RayHit Scene::intersect(const Vec3& origin, const Vec3& dir, double t_min, double t_max) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  initRay(rh, origin, dir, t_min, t_max);
  rtcIntersect1(embree_->scene, &context, &rh);
  RayHit out;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return out;
  out.hit = true;
  out.distance = rh.ray.tfar;
  out.point = origin + dir * out.distance;
  out.triangle = rh.hit.primID;
  out.temperature = interpolateTemperature(mesh_, rh.hit.primID, rh.hit.u, rh.hit.v);
  return out;
}

void Scene::intersectMany(const Vec3& origin, const Vec3* dirs, int n, double t_min, double t_max,
                          float* distance, float* temperature) const {
  // Coherent packets of 16 rays (a camera row's neighbours: one traversal of the BVH for
  // all of them, 16-wide where the CPU has AVX-512, two 8-wide otherwise), 4 packets a
  // chunk. Chunks are independent (each ray's result is its own), so threads take them in
  // any order: the same values for any thread count; dynamic, so that a thread the OS delays
  // does not hold up the others.
  constexpr int kPacket = 16;
  constexpr int kChunk = 4 * kPacket;
  const int n_chunks = (n + kChunk - 1) / kChunk;
  const float org[3] = {static_cast<float>(origin.x()), static_cast<float>(origin.y()),
                        static_cast<float>(origin.z())};
#pragma omp parallel for schedule(dynamic, 1) if (n_chunks > 1)
  for (int chunk = 0; chunk < n_chunks; ++chunk) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    const int chunk_end = std::min(n, (chunk + 1) * kChunk);
    for (int start = chunk * kChunk; start < chunk_end; start += kPacket) {
      const int m = std::min(kPacket, chunk_end - start);
      alignas(64) RTCRayHit16 rh;
      alignas(64) int valid[kPacket];
      for (int k = 0; k < kPacket; ++k) {
        const bool on = k < m;
        valid[k] = on ? -1 : 0;
        const Vec3& d = dirs[start + (on ? k : 0)];
        rh.ray.org_x[k] = org[0];
        rh.ray.org_y[k] = org[1];
        rh.ray.org_z[k] = org[2];
        rh.ray.dir_x[k] = static_cast<float>(d.x());
        rh.ray.dir_y[k] = static_cast<float>(d.y());
        rh.ray.dir_z[k] = static_cast<float>(d.z());
        rh.ray.tnear[k] = static_cast<float>(t_min);
        rh.ray.tfar[k] = static_cast<float>(t_max);
        rh.ray.time[k] = 0.0f;
        rh.ray.mask[k] = 0xFFFFFFFFu;
        rh.ray.id[k] = 0;
        rh.ray.flags[k] = 0;
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, embree_->scene, &context, &rh);
      for (int k = 0; k < m; ++k) {
        if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
          distance[start + k] = std::numeric_limits<float>::quiet_NaN();
          if (temperature) temperature[start + k] = std::numeric_limits<float>::quiet_NaN();
        } else {
          distance[start + k] = rh.ray.tfar[k];
          if (temperature)
            temperature[start + k] =
                interpolateTemperature(mesh_, rh.hit.primID[k], rh.hit.u[k], rh.hit.v[k]);
        }
      }
    }
  }
}

double Scene::distanceToSurface(const Vec3& p, double max_distance) const {
  RTCPointQuery query;
  query.x = static_cast<float>(p.x());
  query.y = static_cast<float>(p.y());
  query.z = static_cast<float>(p.z());
  query.time = 0.0f;
  query.radius = static_cast<float>(max_distance);
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  PointQueryData data{&mesh_, static_cast<float>(max_distance)};
  rtcPointQuery(embree_->scene, &query, &context, pointQueryCallback, &data);
  return std::min<double>(data.best, max_distance);
}

bool Scene::touchesEllipsoid(const Vec3& center, const Vec3& semi_axes) const {
  RTCPointQuery query;
  query.x = static_cast<float>(center.x());
  query.y = static_cast<float>(center.y());
  query.z = static_cast<float>(center.z());
  query.time = 0.0f;
  query.radius = static_cast<float>(semi_axes.maxCoeff());  // the ellipsoid's bounding sphere
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  EllipsoidQueryData data{&mesh_, center.cast<float>(), semi_axes.cast<float>().cwiseInverse(),
                          false};
  rtcPointQuery(embree_->scene, &query, &context, ellipsoidQueryCallback, &data);
  return data.touched;
}

double Scene::ellipsoidClearance(const Vec3& center, const Vec3& semi_axes, double cap,
                                 double tol) const {
  if (!touchesEllipsoid(center, semi_axes + Vec3::Constant(cap))) return cap;
  if (touchesEllipsoid(center, semi_axes)) return 0.0;
  double lo = 0.0, hi = cap;  // clear at lo, touching at hi
  while (hi - lo > tol) {
    const double mid = 0.5 * (lo + hi);
    (touchesEllipsoid(center, semi_axes + Vec3::Constant(mid)) ? hi : lo) = mid;
  }
  return lo;
}

}  // namespace mmx
