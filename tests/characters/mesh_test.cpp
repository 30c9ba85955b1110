#include <doctest/doctest.h>

#include <cstring>

#include "synmov/characters.h"

using namespace synmov;

namespace {

/// Every surface of every part at every key frame must be a valid shadow caster.
void check_model_closed(const CharacterModel& m, std::uint64_t seed) {
  for (const Part* p : {&m.legs, &m.torso, &m.head})
    for (const Surface& s : p->surfaces)
      for (int f = 0; f < p->frame_count; ++f) {
        const std::span<const glm::vec3> pos(s.positions.data() + std::size_t(f) * s.vertex_count,
                                             s.vertex_count);
        const MeshCheckReport r = check_mesh(pos, s.indices);
        if (!r.valid_shadow_caster()) {
          INFO("seed " << seed << " part " << p->name << " surface " << s.name << " frame " << f
                       << ": " << r.summary());
          CHECK(r.valid_shadow_caster());
          return;
        }
      }
}

std::string pose_hash(const PersonPose& pose) {
  std::vector<std::uint8_t> bytes;
  for (const Mesh& m : pose.meshes) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(m.positions.data());
    bytes.insert(bytes.end(), p, p + m.positions.size() * sizeof(glm::vec3));
    const auto* n = reinterpret_cast<const std::uint8_t*>(m.normals.data());
    bytes.insert(bytes.end(), n, n + m.normals.size() * sizeof(glm::vec3));
  }
  return sha256_hex(bytes);
}

PersonPose walk_pose(std::uint64_t seed, std::uint64_t id, int frames) {
  const CharacterModel m = build_procedural_person(draw_person_params(seed, id));
  Animator a(m);
  CharacterInput in;
  in.velocity = {1.3, 0.2};
  in.heading = 0.1;
  a.reset(in);
  for (int i = 0; i < frames; ++i) {
    in.position += glm::dvec3(in.velocity, 0.0) * 0.04;
    a.step(in, 0.04);
  }
  return pose_person(m, a.state(), std::uint16_t(id));
}

}  // namespace

TEST_SUITE("characters") {
  TEST_CASE("procedural people are closed outward 2-manifolds for 200 seeds, every key frame") {
    for (std::uint64_t seed = 1; seed <= 200; ++seed) {
      const CharacterModel m = build_procedural_person(draw_person_params(seed, seed * 7 + 1));
      check_model_closed(m, seed);
    }
  }

  TEST_CASE("mesh detail scales the triangle count and keeps every surface closed") {
    std::size_t previous = 0;
    for (double detail : {0.25, 0.5, 1.0, 2.0}) {
      PersonParams p = draw_person_params(5, 5);
      p.mesh_detail = detail;
      const CharacterModel m = build_procedural_person(p);
      check_model_closed(m, 5);
      std::size_t tris = 0;
      for (const Part* part : {&m.legs, &m.torso, &m.head})
        for (const Surface& s : part->surfaces) tris += s.indices.size() / 3;
      CHECK(tris > previous);
      previous = tris;
      if (detail == 1.0) {
        CHECK(tris >= 1000);
        CHECK(tris <= 3000);
      }
    }
    PersonParams bad;
    bad.mesh_detail = 0.0;
    CHECK_THROWS_AS(build_procedural_person(bad), Error);
    bad = PersonParams{};
    bad.height = std::nan("");
    CHECK_THROWS_AS(build_procedural_person(bad), Error);
  }

  TEST_CASE("posed people stay closed and keep their triangle count in range") {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const PersonPose pose = walk_pose(seed, 3, 17);
      const std::size_t tris = pose.triangle_count();
      CHECK(tris >= 1000);
      CHECK(tris <= 3000);
      for (const Mesh& mesh : pose.meshes) {
        const MeshCheckReport r = check_mesh(mesh);
        INFO(mesh.name << ": " << r.summary());
        CHECK(r.valid_shadow_caster());
        CHECK(mesh.instance_id == 3);
        CHECK(mesh.material >= 0);
        CHECK(std::size_t(mesh.material) < pose.materials.size());
      }
    }
  }

  TEST_CASE("mesh check finds holes, flipped triangles, non-manifold edges and degenerates") {
    const CharacterModel m = build_procedural_person(PersonParams{});
    const Surface& s = m.head.surfaces[1];  // hair: one ellipsoid
    std::vector<glm::vec3> pos(s.positions.begin(), s.positions.begin() + s.vertex_count);
    std::vector<std::uint32_t> idx = s.indices;
    REQUIRE(check_mesh(pos, idx).valid_shadow_caster());
    CHECK(check_mesh(pos, idx).components == 1);

    auto hole = idx;
    hole.resize(hole.size() - 3);
    CHECK(check_mesh(pos, hole).boundary_edges == 3);
    CHECK_FALSE(check_mesh(pos, hole).valid_shadow_caster());

    auto flipped = idx;
    std::swap(flipped[0], flipped[1]);
    CHECK(check_mesh(pos, flipped).inconsistent_edges > 0);
    CHECK_FALSE(check_mesh(pos, flipped).valid_shadow_caster());

    auto inside_out = idx;
    for (std::size_t t = 0; t < inside_out.size(); t += 3)
      std::swap(inside_out[t], inside_out[t + 1]);
    const MeshCheckReport io = check_mesh(pos, inside_out);
    CHECK(io.closed());
    CHECK(io.signed_volume < 0);
    CHECK_FALSE(io.valid_shadow_caster());

    auto extra = idx;
    extra.insert(extra.end(), {idx[0], idx[1], idx[2]});
    CHECK(check_mesh(pos, extra).non_manifold_edges > 0);

    auto degenerate = pos;
    degenerate[idx[1]] = degenerate[idx[0]];
    CHECK(check_mesh(degenerate, idx).degenerate_triangles > 0);

    auto bad = idx;
    bad[4] = std::uint32_t(pos.size() + 5);
    CHECK(check_mesh(pos, bad).bad_indices == 1);

    // Two closed spheres sharing one vertex (a bow tie) are not a 2-manifold.
    std::vector<glm::vec3> two = pos;
    const glm::vec3 north = pos[0];
    for (const glm::vec3& p : pos) two.push_back(2.0f * north - p);  // point-mirrored copy
    std::vector<std::uint32_t> idx2 = idx;
    const std::uint32_t n = std::uint32_t(pos.size());
    for (std::size_t t = 0; t < idx.size(); t += 3)
      for (int k : {0, 2, 1}) idx2.push_back(idx[t + k] == 0 ? 0 : idx[t + k] + n);
    const MeshCheckReport bow = check_mesh(two, idx2);
    CHECK(bow.non_manifold_vertices == 1);
    CHECK_FALSE(bow.valid_shadow_caster());
  }

  TEST_CASE("welding joins vertices split at seams") {
    // A tetrahedron with one vertex duplicated is open until welded.
    std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 0}};
    std::vector<std::uint32_t> idx = {0, 2, 1, 0, 1, 3, 4, 3, 2, 1, 2, 3};
    CHECK_FALSE(check_mesh(p, idx).closed());
    MeshCheckOptions o;
    o.weld_equal_positions = true;
    const MeshCheckReport r = check_mesh(p, idx, o);
    CHECK(r.closed());
    CHECK(r.valid_shadow_caster());
    CHECK(r.signed_volume == doctest::Approx(1.0 / 6));
  }

  TEST_CASE("the same seed gives the same people, other seeds other people") {
    const std::string a = pose_hash(walk_pose(42, 5, 30));
    const std::string b = pose_hash(walk_pose(42, 5, 30));
    CHECK(a == b);
    CHECK(pose_hash(walk_pose(43, 5, 30)) != a);
    CHECK(pose_hash(walk_pose(42, 6, 30)) != a);
    const PersonParams p1 = draw_person_params(9, 1), p2 = draw_person_params(9, 1);
    CHECK(p1.height == p2.height);
    CHECK(std::memcmp(&p1.shirt, &p2.shirt, sizeof p1.shirt) == 0);
  }

  TEST_CASE("person parameters vary within their ranges") {
    double hmin = 10, hmax = 0;
    for (std::uint64_t id = 0; id < 300; ++id) {
      const PersonParams p = draw_person_params(1, id);
      CHECK(p.height >= 1.5);
      CHECK(p.height <= 1.95);
      CHECK(p.build >= 0.85);
      CHECK(p.build <= 1.2);
      hmin = std::min(hmin, p.height);
      hmax = std::max(hmax, p.height);
      const CharacterModel m = build_procedural_person(p);
      if (id < 20) CHECK(m.height == doctest::Approx(p.height).epsilon(0.05));
    }
    CHECK(hmax - hmin > 0.2);
  }
}

TEST_SUITE("characters") {
  TEST_CASE("person parameters take their draws in the documented order, whatever the compiler") {
    // The stream's draws, in order: height (normal), build, skin tone, hair, then shirt r, g, b,
    // trousers r, g, b, shoes r, g, b, hair volume. Random draws as arguments of one call come out
    // in a compiler-chosen order (g++ and clang++ differ), which this test would catch.
    for (std::uint64_t id : {1u, 7u, 42u}) {
      const synmov::PersonParams p = synmov::draw_person_params(99, id);
      synmov::RandomStream rs(99, id, synmov::StreamPurpose::PersonParams);
      (void)rs.normal();
      (void)rs.uniform();
      (void)rs.uniform();
      (void)rs.next_u64();
      const float r = float(rs.uniform(0.03, 0.8));
      const float g = float(rs.uniform(0.03, 0.8));
      const float b = float(rs.uniform(0.03, 0.8));
      CHECK(p.shirt == glm::vec3(r, g, b));
    }
  }
}
