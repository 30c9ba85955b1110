// Model validation, posing into world-space meshes, motion metrics.
#include <algorithm>
#include <cmath>
#include <string>

#include "synmov/characters.h"

namespace synmov {
namespace {

glm::dmat3 rot_z(double a) {
  const double c = det::cos(a), s = det::sin(a);
  return glm::dmat3(glm::dvec3(c, s, 0), glm::dvec3(-s, c, 0), glm::dvec3(0, 0, 1));
}

/// Tag rotations must have length 1 within this (unitless).
constexpr float kUnitQuatTolerance = 1e-3f;

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

void validate_part(const CharacterModel& m, const Part& p, const std::string& where) {
  auto fail = [&](const std::string& field, const std::string& why) {
    throw SceneError(m.name, where + field, why);
  };
  if (p.frame_count < 1) fail("/frame_count", "must be >= 1");
  if (p.tags.size() != p.tag_names.size() * std::size_t(p.frame_count))
    fail("/tags", "size is not tag count times frame count");
  for (std::size_t i = 0; i < p.tags.size(); ++i) {
    const TagFrame& t = p.tags[i];
    const float ql = glm::length(t.rotation);
    if (!finite(t.origin) || !std::isfinite(ql) || std::fabs(ql - 1.0f) > kUnitQuatTolerance)
      fail("/tags/" + std::to_string(i), "origin not finite or rotation not a unit quaternion");
  }
  for (std::size_t si = 0; si < p.surfaces.size(); ++si) {
    const Surface& s = p.surfaces[si];
    const std::string sw = "/surfaces/" + std::to_string(si);
    if (s.positions.size() != s.vertex_count * std::size_t(p.frame_count) ||
        s.normals.size() != s.positions.size())
      fail(sw + "/positions", "size is not vertex count times frame count");
    if (!s.uvs.empty() && s.uvs.size() != s.vertex_count)
      fail(sw + "/uvs", "size is not the vertex count");
    if (s.indices.size() % 3 != 0) fail(sw + "/indices", "size is not a multiple of 3");
    for (std::uint32_t i : s.indices)
      if (i >= s.vertex_count) fail(sw + "/indices", "index out of range");
    if (s.material < 0 || std::size_t(s.material) >= m.materials.size())
      fail(sw + "/material", "index out of range");
    for (const glm::vec3& v : s.positions)
      if (!finite(v)) fail(sw + "/positions", "not finite");
    for (const glm::vec3& v : s.normals)
      if (!finite(v)) fail(sw + "/normals", "not finite");
  }
}

}  // namespace

int Part::find_tag(std::string_view n) const {
  for (std::size_t i = 0; i < tag_names.size(); ++i)
    if (tag_names[i] == n) return int(i);
  return -1;
}

void validate_model(const CharacterModel& m) {
  validate_part(m, m.legs, "/legs");
  validate_part(m, m.torso, "/torso");
  validate_part(m, m.head, "/head");
  if (m.tag_torso < 0 || std::size_t(m.tag_torso) >= m.legs.tag_names.size())
    throw SceneError(m.name, "/legs/tag_torso", "the legs have no tag_torso");
  if (m.tag_head < 0 || std::size_t(m.tag_head) >= m.torso.tag_names.size())
    throw SceneError(m.name, "/torso/tag_head", "the torso has no tag_head");
  for (int c = 0; c < kAnimClassCount; ++c) {
    const ClassAnimation& ca = m.classes[c];
    const std::string w = "/classes/" + std::string(anim_class_name(AnimClass(c)));
    auto range_ok = [](const FrameRange& r, int frames) {
      return r.count >= 1 && r.first >= 0 && r.first + r.count <= frames && r.period >= 0 &&
             std::isfinite(r.period);
    };
    if (!range_ok(ca.legs, m.legs.frame_count))
      throw SceneError(m.name, w + "/legs", "frame range outside the legs frames");
    if (!range_ok(ca.torso, m.torso.frame_count))
      throw SceneError(m.name, w + "/torso", "frame range outside the torso frames");
    if (c != int(AnimClass::Idle) && !(ca.cycle_distance > 0 && std::isfinite(ca.cycle_distance)))
      throw SceneError(m.name, w + "/cycle_distance", "must be finite and > 0");
    if (!(ca.idle_period > 0 && std::isfinite(ca.idle_period)))
      throw SceneError(m.name, w + "/idle_period", "must be finite and > 0");
  }
  for (const FootMarker& f : m.feet) {
    if (f.surface < 0 || std::size_t(f.surface) >= m.legs.surfaces.size() ||
        std::size_t(f.first_vertex) + f.vertex_count > m.legs.surfaces[f.surface].vertex_count ||
        f.vertex_count == 0)
      throw SceneError(m.name, "/feet", "foot marker outside the legs surfaces");
  }
}

std::size_t PersonPose::triangle_count() const {
  std::size_t n = 0;
  for (const Mesh& m : meshes) n += m.indices.size() / 3;
  return n;
}

PersonPose pose_person(const CharacterModel& model, const CharacterState& state,
                       std::uint16_t person_id, const AnimatorConfig& config) {
  const LocalPose local = evaluate_local_pose(model, state, config);
  // Rigid transforms x -> R x + t, in double, rounded to float once per vertex.
  struct Xf {
    glm::dmat3 R;
    glm::dvec3 t;
  };
  Xf xf[3];
  xf[0] = {rot_z(state.heading + state.legs_yaw), state.position};
  const TagFrame& tt = local.tags[0][std::size_t(model.tag_torso)];
  // The torso turns back by the legs yaw so it faces the heading, then the client rotation.
  xf[1].R = xf[0].R * glm::dmat3(glm::mat3_cast(tt.rotation)) * rot_z(-state.legs_yaw) *
            glm::dmat3(glm::mat3_cast(state.joints.torso));
  xf[1].t = xf[0].t + xf[0].R * glm::dvec3(tt.origin);
  const TagFrame& th = local.tags[1][std::size_t(model.tag_head)];
  xf[2].R = xf[1].R * glm::dmat3(glm::mat3_cast(th.rotation)) *
            glm::dmat3(glm::mat3_cast(state.joints.head));
  xf[2].t = xf[1].t + xf[1].R * glm::dvec3(th.origin);

  PersonPose out;
  out.materials = model.materials;
  const Part* parts[3] = {&model.legs, &model.torso, &model.head};
  const std::string prefix = "person/" + std::to_string(person_id) + "/";
  for (int p = 0; p < 3; ++p) {
    for (std::size_t si = 0; si < parts[p]->surfaces.size(); ++si) {
      const Surface& s = parts[p]->surfaces[si];
      Mesh m;
      m.name = prefix + parts[p]->name + "/" + s.name;
      const auto& lp = local.positions[p][si];
      const auto& ln = local.normals[p][si];
      m.positions.resize(lp.size());
      m.normals.resize(ln.size());
      for (std::size_t v = 0; v < lp.size(); ++v) {
        m.positions[v] = glm::vec3(xf[p].R * glm::dvec3(lp[v]) + xf[p].t);
        m.normals[v] = glm::vec3(glm::normalize(xf[p].R * glm::dvec3(ln[v])));
      }
      m.uvs = s.uvs;
      m.indices = s.indices;
      m.material = s.material;
      m.instance_id = person_id;
      out.meshes.push_back(std::move(m));
    }
  }
  return out;
}

void append_pose(const PersonPose& pose, std::vector<Mesh>& dynamic,
                 std::vector<Material>& dynamic_materials) {
  const int offset = int(dynamic_materials.size());
  dynamic_materials.insert(dynamic_materials.end(), pose.materials.begin(), pose.materials.end());
  for (const Mesh& m : pose.meshes) {
    dynamic.push_back(m);
    dynamic.back().material += offset;
  }
}

void append_pose(PersonPose&& pose, std::vector<Mesh>& dynamic,
                 std::vector<Material>& dynamic_materials) {
  const int offset = int(dynamic_materials.size());
  dynamic_materials.insert(dynamic_materials.end(), pose.materials.begin(), pose.materials.end());
  for (Mesh& m : pose.meshes) {
    m.material += offset;
    dynamic.push_back(std::move(m));
  }
  pose.meshes.clear();
}

void FootSlideMeter::add(const CharacterModel& model, const PersonPose& pose, double distance) {
  std::vector<std::vector<glm::vec3>> cur;
  for (const FootMarker& f : model.feet) {
    if (std::size_t(f.surface) >= pose.meshes.size())
      throw Error("FootSlideMeter: pose lacks the legs.");
    const Mesh& m = pose.meshes[std::size_t(f.surface)];
    if (std::size_t(f.first_vertex) + f.vertex_count > m.positions.size())
      throw Error("FootSlideMeter: foot vertices outside the mesh.");
    cur.emplace_back(m.positions.begin() + f.first_vertex,
                     m.positions.begin() + f.first_vertex + f.vertex_count);
  }
  if (have_previous_) {
    distance_ += distance;
    for (std::size_t k = 0; k < cur.size(); ++k) {
      const auto& a = previous_[k];
      const auto& b = cur[k];
      std::size_t lowest = 0;
      float za = a[0].z, zb = b[0].z;
      for (std::size_t v = 0; v < a.size(); ++v) {
        if (a[v].z < a[lowest].z) lowest = v;
        za = std::min(za, a[v].z);
        zb = std::min(zb, b[v].z);
      }
      if (za < contact_height_ && zb < contact_height_) {
        const double d =
            glm::length(glm::dvec2(b[lowest].x - a[lowest].x, b[lowest].y - a[lowest].y));
        slide_ += d;
        max_step_ = std::max(max_step_, d);
      }
    }
  }
  previous_ = std::move(cur);
  have_previous_ = true;
}

double max_vertex_jump(const PersonPose& a, const PersonPose& b) {
  if (a.meshes.size() != b.meshes.size()) throw Error("max_vertex_jump: poses differ in meshes.");
  double worst = 0;
  for (std::size_t i = 0; i < a.meshes.size(); ++i) {
    const auto& pa = a.meshes[i].positions;
    const auto& pb = b.meshes[i].positions;
    if (pa.size() != pb.size()) throw Error("max_vertex_jump: poses differ in vertices.");
    for (std::size_t v = 0; v < pa.size(); ++v)
      worst = std::max(worst, glm::length(glm::dvec3(pb[v]) - glm::dvec3(pa[v])));
  }
  return worst;
}

}  // namespace synmov
