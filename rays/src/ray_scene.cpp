// Embree 3 ray queries. Embree only decides WHICH triangle a ray hits (and whether a segment is
// blocked); the distance and normal callers use are recomputed here in scalar double on that
// triangle, because Embree's float hit distances differ by a few ulp between its SIMD kernels
// (AVX2 / AVX-512) and the crowd and the light bake must give the same bits on every CPU.
#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <string>

#include "synmov/rays.h"

namespace synmov {

namespace {

// Triangles whose normal is this close to parallel to a ray give no double-precision hit
// (grazing): |n . d| / |n| below this, 1 (a cosine).
constexpr double kGrazingCosine = 1e-12;

void embree_error(void*, RTCError code, const char* str) {
  // Reported through rtcGetDeviceError after each build step; nothing to do here.
  (void)code;
  (void)str;
}

}  // namespace

struct RayScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

RayScene::RayScene(const StaticGeometry& geometry) {
  std::vector<glm::dvec3> v;
  for (const Mesh& m : geometry.meshes) {
    for (std::size_t k = 0; k + 2 < m.indices.size(); k += 3)
      for (int j = 0; j < 3; ++j) {
        const std::uint32_t i = m.indices[k + j];
        if (i >= m.positions.size())
          throw Error("rays: mesh '" + m.name + "' has an index beyond its vertices");
        v.push_back(glm::dvec3(m.positions[i]));
      }
  }
  build(std::move(v));
}

RayScene::RayScene(std::vector<glm::dvec3> triangles) {
  if (triangles.size() % 3 != 0)
    throw Error("rays: a triangle list needs 3 vertices per triangle (got " +
                std::to_string(triangles.size()) + " vertices)");
  build(std::move(triangles));
}

void RayScene::build(std::vector<glm::dvec3> vertices) {
  tri_ = std::move(vertices);
  impl_ = std::make_unique<Impl>();
  // One build thread: the BVH (and so the tie-breaking between triangles sharing an edge) does
  // not depend on how many cores the machine has.
  impl_->device = rtcNewDevice("threads=1");
  if (!impl_->device) throw Error("rays: Embree device could not be created");
  rtcSetDeviceErrorFunction(impl_->device, embree_error, nullptr);
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  const std::size_t n = tri_.size() / 3;
  if (n > 0) {
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), tri_.size()));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n));
    if (!vb || !ib) throw Error("rays: Embree buffers could not be allocated");
    for (std::size_t i = 0; i < tri_.size(); ++i) {
      // Double triangles are kept at float precision so Embree and the double code agree on
      // the same geometry.
      const glm::vec3 f(tri_[i]);
      tri_[i] = glm::dvec3(f);
      vb[3 * i] = f.x;
      vb[3 * i + 1] = f.y;
      vb[3 * i + 2] = f.z;
    }
    for (std::size_t i = 0; i < 3 * n; ++i) ib[i] = unsigned(i);
    rtcCommitGeometry(g);
    rtcAttachGeometry(impl_->scene, g);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(impl_->scene);
  const RTCError err = rtcGetDeviceError(impl_->device);
  if (err != RTC_ERROR_NONE)
    throw Error("rays: Embree scene build failed (error " + std::to_string(int(err)) + ")");
}

RayScene::~RayScene() = default;
RayScene::RayScene(RayScene&&) noexcept = default;
RayScene& RayScene::operator=(RayScene&&) noexcept = default;

std::optional<RayHit> RayScene::intersect(glm::dvec3 o, glm::dvec3 d, double tmax) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = float(o.x);
  rh.ray.org_y = float(o.y);
  rh.ray.org_z = float(o.z);
  rh.ray.dir_x = float(d.x);
  rh.ray.dir_y = float(d.y);
  rh.ray.dir_z = float(d.z);
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = float(tmax);
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xffffffffu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  const std::uint32_t t = rh.hit.primID;
  const glm::dvec3 v0 = tri_[3 * t], v1 = tri_[3 * t + 1], v2 = tri_[3 * t + 2];
  const glm::dvec3 e1 = v1 - v0, e2 = v2 - v0;
  const glm::dvec3 n(e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z,
                     e1.x * e2.y - e1.y * e2.x);
  const double nl = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
  const double nd = n.x * d.x + n.y * d.y + n.z * d.z;
  if (!(nl > 0) || !(std::abs(nd) > kGrazingCosine * nl)) return std::nullopt;
  const glm::dvec3 w = v0 - o;
  const double dist = (n.x * w.x + n.y * w.y + n.z * w.z) / nd;
  if (!(dist >= 0) || !std::isfinite(dist)) return std::nullopt;
  RayHit h;
  h.distance = std::min(dist, tmax);
  h.normal = (nd > 0 ? -n : n) / nl;
  h.triangle = t;
  return h;
}

bool RayScene::occluded(glm::dvec3 a, glm::dvec3 b) const {
  const glm::dvec3 e = b - a;
  const double len = std::sqrt(e.x * e.x + e.y * e.y + e.z * e.z);
  if (!(len > 0)) return false;
  const glm::dvec3 d = e / len;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r;
  r.org_x = float(a.x);
  r.org_y = float(a.y);
  r.org_z = float(a.z);
  r.dir_x = float(d.x);
  r.dir_y = float(d.y);
  r.dir_z = float(d.z);
  r.tnear = 0.0f;
  r.tfar = float(len);
  r.time = 0.0f;
  r.mask = 0xffffffffu;
  r.id = 0;
  r.flags = 0;
  rtcOccluded1(impl_->scene, &ctx, &r);
  return r.tfar == -std::numeric_limits<float>::infinity();
}

}  // namespace synmov
