// Shadow volumes: stencil masks against exact ray casts, camera inside a volume, casters behind
// the camera and touching the receiver, overlapping casters, coloured lights, culling, caster
// validation, and both backends giving the same bits.
#include <doctest/doctest.h>

#include "test_meshes.h"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "synmov/lib.h"
#include "synmov/raster.h"
#if SYNMOV_SHADOWS_HAVE_GL
#include "synmov/gl_backend.h"
#endif
#if SYNMOV_SHADOWS_HAVE_CHARACTERS
#include "synmov/characters.h"
#endif

using namespace synmov;

namespace {

using synmov::test::box_mesh;

struct TestScene {
  Scene scene;
  StaticGeometry statics;
  std::vector<Mesh> casters;
  std::vector<Material> materials{Material{glm::vec3(0.8f, 0.7f, 0.6f), -1}};
  Camera camera;
  DrawList list;
  ShadowVolumes volumes;

  void build() {
    std::vector<ShadingLight> lights;
    list = make_draw_list(scene, statics, casters, materials, camera);
    volumes = build_shadow_volumes(casters, list.lights, camera);
    list.shadows = &volumes;
  }
};

// A 20 m x 20 m floor (z = 0) and a back wall, a camera looking down at it.
std::unique_ptr<TestScene> floor_scene(int w = 160, int h = 120) {
  auto s = std::make_unique<TestScene>();
  s->scene.ambient = glm::vec3(0.05f);
  Mesh floor;
  floor.name = "floor";
  floor.object_id = 1;
  const float e = 10.0f;
  floor.positions = {{-e, -e, 0}, {e, -e, 0}, {e, e, 0}, {-e, e, 0}};
  floor.normals.assign(4, glm::vec3(0, 0, 1));
  floor.indices = {0, 1, 2, 0, 2, 3};
  s->statics.meshes.push_back(floor);
  s->statics.materials.push_back(Material{glm::vec3(0.6f), -1});
  s->camera.width = w;
  s->camera.height = h;
  s->camera.fx = s->camera.fy = 0.9 * w;
  s->camera.cx = (w - 1) / 2.0;
  s->camera.cy = (h - 1) / 2.0;
  s->camera.look_at({0, -6, 4}, {0, 0, 0});
  return s;
}

PointLight light(glm::dvec3 at, glm::vec3 intensity) {
  PointLight l;
  l.position = at;
  l.intensity = intensity;
  l.constant = 1.0f;
  l.quadratic = 0.05f;
  return l;
}

constexpr ChannelMask kShadowAll =
    kChannelRgb | kChannelDepth | kChannelInstance | kChannelShadow | kChannelLabels;

FrameBuffers render_sw(const DrawList& list, ChannelMask ch = kShadowAll, int threads = 1,
                       bool simd = true) {
  SoftwareRasterConfig cfg;
  cfg.use_simd = simd;
  RenderOptions o;
  o.channels = ch;
  o.threads = threads;
  return make_software_renderer(cfg)->render(list, o);
}

// Counts (pixel, light) pairs; the stencil may only disagree with ray casts where the ray to
// the light passes within kEdgeBand of a silhouette edge.
constexpr double kEdgeBand = 0.03;  // metres

void check_agreement(const TestScene& s, const FrameBuffers& fb, std::int64_t min_shadowed = 1) {
  const ShadowAgreement a =
      compare_shadow_mask(s.volumes, fb.depth, fb.shadow_stencil, 1, kEdgeBand);
  std::int64_t shadowed = 0;
  for (std::uint16_t m : fb.shadow_stencil.pixels) shadowed += m != 0;
  CHECK(shadowed >= min_shadowed);
  CHECK(a.sampled > 0);
  CHECK(a.disagree_far == 0);
  CHECK(double(a.disagree) <= 0.01 * double(a.sampled));
  MESSAGE("sampled " << a.sampled << " disagree " << a.disagree << " shadowed " << shadowed);
}

}  // namespace

TEST_SUITE("shadows") {
  TEST_CASE("stencil shadow of a box on the floor agrees with ray casts") {
    auto s = floor_scene();
    s->scene.lights.push_back(light({1.5, 1.0, 5.0}, glm::vec3(20.0f)));
    s->casters.push_back(box_mesh("box", {-0.5, -0.5, 0.6}, {0.5, 0.5, 1.4}, 7));
    s->build();
    CHECK(s->volumes.stats.volumes_drawn == 1);
    const FrameBuffers fb = render_sw(s->list);
    check_agreement(*s, fb, 100);
    // The shadow instance is the box's id wherever the floor is shadowed.
    int with_id = 0, shadowed_floor = 0;
    for (std::size_t i = 0; i < fb.shadow.pixels.size(); ++i)
      if (fb.shadow.pixels[i] != 0 && fb.instance.pixels[i] == 0) {
        ++shadowed_floor;
        with_id += fb.shadow_instance.pixels[i] == 7;
      }
    CHECK(shadowed_floor > 0);
    CHECK(with_id >= shadowed_floor * 95 / 100);
    // Labels: 255 on the box, 50 on its shadow.
    for (std::size_t i = 0; i < fb.labels.pixels.size(); ++i) {
      if (fb.instance.pixels[i] != 0)
        CHECK(fb.labels.pixels[i] == 255);
      else if (fb.shadow.pixels[i] != 0)
        CHECK(fb.labels.pixels[i] == 50);
      else
        CHECK(fb.labels.pixels[i] == 0);
    }
  }

  TEST_CASE("camera inside the shadow volume still sees the right shadow") {
    auto s = floor_scene();
    // The camera sits between a large slab and the floor, in the slab's shadow.
    s->scene.lights.push_back(light({0.0, 0.0, 6.0}, glm::vec3(30.0f)));
    s->casters.push_back(box_mesh("slab", {-3, -8, 3.0}, {3, 2, 3.3}, 3));
    s->camera.look_at({0, -4, 1.5}, {0, 0, 0});
    s->build();
    const FrameBuffers fb = render_sw(s->list);
    check_agreement(*s, fb, 1000);
  }

  TEST_CASE("caster partly behind the camera") {
    auto s = floor_scene();
    s->scene.lights.push_back(light({4.0, -9.0, 6.0}, glm::vec3(30.0f)));
    // The bar runs from behind the camera (y = -6) to in front of it.
    s->casters.push_back(box_mesh("bar", {-0.3, -8.0, 2.0}, {0.3, 1.0, 2.4}, 4));
    s->build();
    CHECK(s->volumes.stats.volumes_drawn == 1);
    MESSAGE("tris " << s->volumes.stats.volume_triangles << " reach-culled "
                    << s->volumes.stats.volumes_out_of_reach << " view-culled "
                    << s->volumes.stats.volumes_outside_view);
    const FrameBuffers fb = render_sw(s->list);
    check_agreement(*s, fb, 100);
  }

  TEST_CASE("caster touching the receiver") {
    auto s = floor_scene();
    s->scene.lights.push_back(light({2.0, 2.0, 4.0}, glm::vec3(20.0f)));
    s->casters.push_back(box_mesh("crate", {-0.5, -0.5, 0.0}, {0.5, 0.5, 1.0}, 5));
    s->build();
    const FrameBuffers fb = render_sw(s->list);
    check_agreement(*s, fb, 100);
  }

  TEST_CASE("two overlapping casters: a stencil count of 2 is still shadow") {
    auto s = floor_scene();
    s->scene.lights.push_back(light({0.0, 0.0, 6.0}, glm::vec3(30.0f)));
    s->casters.push_back(box_mesh("upper", {-0.6, -0.6, 2.5}, {0.6, 0.6, 2.9}, 1));
    s->casters.push_back(box_mesh("lower", {-0.3, -0.3, 1.0}, {0.9, 0.9, 1.3}, 2));
    s->build();
    const FrameBuffers fb = render_sw(s->list);
    check_agreement(*s, fb, 100);
    // Where both block the light, the ray cast sees two blockers and the stencil a count of 2;
    // the mask must still say blocked there, and the shadow id is the lower (nearer) caster.
    int both = 0, lower_id = 0;
    for (int y = 0; y < fb.depth.height; ++y)
      for (int x = 0; x < fb.depth.width; ++x) {
        if (fb.instance.at(x, y) != 0 || !std::isfinite(fb.depth.at(x, y))) continue;
        const glm::dvec3 p = back_project(s->camera, x, y, fb.depth.at(x, y));
        // Straight below both boxes' overlap (light above the centre).
        if (std::abs(p.x - 0.15) < 0.1 && std::abs(p.y - 0.15) < 0.1 && p.z < 0.01) {
          ++both;
          CHECK(fb.shadow_stencil.at(x, y) == 1);
          CHECK(fb.shadow.at(x, y) == 1);  // and visibly darker for it
          lower_id += fb.shadow_instance.at(x, y) == 2;
        }
      }
    CHECK(both > 0);
    CHECK(lower_id == both);
  }

  TEST_CASE("coloured lights: the shadow of light A keeps light B's colour") {
    auto s = floor_scene();
    s->scene.lights.push_back(light({-2.0, 0.0, 5.0}, glm::vec3(20.0f, 0.0f, 0.0f)));
    s->scene.lights.push_back(light({2.0, 0.0, 5.0}, glm::vec3(0.0f, 20.0f, 0.0f)));
    s->casters.push_back(box_mesh("box", {-0.4, -0.4, 1.0}, {0.4, 0.4, 1.8}, 9));
    s->build();
    const FrameBuffers fb = render_sw(s->list);
    // The same frame lit by the green light only, no shadows: in light A's shadow (and out of
    // B's) the colour must be exactly that.
    auto g = floor_scene();
    g->scene.lights.push_back(s->scene.lights[1]);
    g->casters = s->casters;
    g->list = make_draw_list(g->scene, g->statics, g->casters, g->materials, g->camera);
    const FrameBuffers green = render_sw(g->list, kChannelRgb);
    int n = 0;
    for (std::size_t i = 0; i < fb.shadow.pixels.size(); ++i)
      if (fb.shadow_stencil.pixels[i] == 1 && fb.instance.pixels[i] == 0) {
        ++n;
        CHECK(fb.shadow.pixels[i] == 1);  // darker by far more than 10 %
        for (int c = 0; c < 3; ++c) CHECK(fb.rgb.pixels[3 * i + c] == green.rgb.pixels[3 * i + c]);
        // Only the grey ambient is left of red there; green is lit.
        CHECK(int(fb.rgb.pixels[3 * i + 1]) > int(fb.rgb.pixels[3 * i + 0]) + 40);
      }
    CHECK(n > 50);
  }

  TEST_CASE("a light the camera cannot see the effect of does no shadow work") {
    auto s = floor_scene();
    // Far behind the camera with a 20 m radius: its light ends long before the view.
    PointLight far = light({0.0, -200.0, 3.0}, glm::vec3(1.0f));
    far.quadratic = 4.0f;
    far.radius = 20.0;
    s->scene.lights.push_back(far);
    s->casters.push_back(box_mesh("near_far_light", {-0.5, -200.5, 0.0}, {0.5, -199.5, 1.0}, 1));
    // And a caster behind the camera whose volume points away from the view.
    s->scene.lights.push_back(light({0.0, -10.0, 1.0}, glm::vec3(20.0f)));
    s->casters.push_back(box_mesh("behind", {-0.5, -13.0, 0.5}, {0.5, -12.0, 1.5}, 2));
    s->build();
    CHECK(s->volumes.stats.volumes_drawn == 0);
    CHECK(s->volumes.stats.volumes_out_of_reach >= 1);
    CHECK(s->volumes.stats.volumes_outside_view >= 1);
    CHECK(s->volumes.volumes.indices.empty());
  }

  TEST_CASE("a caster that is not a closed 2-manifold is refused with its name") {
    Mesh m = box_mesh("leaky_box", {0, 0, 0}, {1, 1, 1}, 1);
    m.indices.resize(m.indices.size() - 3);
    const std::vector<Mesh> casters{m};
    const std::vector<ShadingLight> lights{{glm::vec3(0, 0, 5), glm::vec3(1), glm::vec3(1, 0, 0)}};
    Camera cam;
    CHECK_THROWS_WITH_AS(build_shadow_volumes(casters, lights, cam), doctest::Contains("leaky_box"),
                         Error);
    // Flipped triangle: an edge traversed twice in the same direction.
    Mesh f = box_mesh("flipped_box", {0, 0, 0}, {1, 1, 1}, 1);
    std::swap(f.indices[0], f.indices[1]);
    const std::vector<Mesh> casters2{f};
    CHECK_THROWS_WITH_AS(build_shadow_volumes(casters2, lights, cam),
                         doctest::Contains("flipped_box"), Error);
  }

  TEST_CASE("shadow output does not depend on threads or SIMD") {
    auto s = floor_scene(200, 150);
    s->scene.lights.push_back(light({-2.0, 0.0, 5.0}, glm::vec3(20.0f, 5.0f, 5.0f)));
    s->scene.lights.push_back(light({2.0, 1.0, 4.0}, glm::vec3(5.0f, 20.0f, 5.0f)));
    s->casters.push_back(box_mesh("a", {-0.4, -0.4, 1.0}, {0.4, 0.4, 1.8}, 1));
    s->casters.push_back(box_mesh("b", {1.0, -1.0, 0.0}, {1.5, -0.5, 2.0}, 2));
    s->build();
    const FrameBuffers a = render_sw(s->list, kShadowAll, 1, true);
    const FrameBuffers b = render_sw(s->list, kShadowAll, 3, false);
    CHECK(a.rgb.pixels == b.rgb.pixels);
    CHECK(a.shadow.pixels == b.shadow.pixels);
    CHECK(a.shadow_stencil.pixels == b.shadow_stencil.pixels);
    CHECK(a.shadow_instance.pixels == b.shadow_instance.pixels);
    CHECK(a.labels.pixels == b.labels.pixels);
    // Without the shadow channels requested, RGB is the same and nothing else comes back.
    const FrameBuffers c = render_sw(s->list, kChannelRgb);
    CHECK(c.rgb.pixels == a.rgb.pixels);
    CHECK(c.depth.empty());
    CHECK(c.shadow.empty());
    CHECK(c.shadow_stencil.empty());
    // Labels alone: the same labels, with shading run for them but no RGB returned.
    const FrameBuffers l = render_sw(s->list, kChannelLabels, 2, true);
    CHECK(l.labels.pixels == a.labels.pixels);
    CHECK(l.rgb.empty());
    CHECK(l.shadow.empty());
    CHECK(l.depth.empty());
  }

  TEST_CASE("shadow ids equal the exact ray cast's nearest caster for 1, 2 and 8 threads") {
    auto s = floor_scene(200, 150);
    // Lights dim enough that the floor's colour never saturates, so that losing any one of
    // them darkens it visibly (the shadow channel, whose ids these are, is the visible shadow).
    s->scene.lights.push_back(light({-2.0, 0.5, 5.0}, glm::vec3(2.0f, 0.5f, 0.5f)));
    s->scene.lights.push_back(light({2.0, 1.0, 4.0}, glm::vec3(0.5f, 2.0f, 0.5f)));
    s->scene.lights.push_back(light({0.0, -3.0, 3.0}, glm::vec3(0.5f, 0.5f, 2.0f)));
    // Stacked and side-by-side boxes, so that many pixels are blocked by several casters at
    // different distances along the rays to different lights.
    s->casters.push_back(box_mesh("low", {-0.6, -0.6, 0.4}, {0.6, 0.6, 0.9}, 1));
    s->casters.push_back(box_mesh("high", {-0.3, -0.3, 1.5}, {0.3, 0.3, 2.0}, 2));
    s->casters.push_back(box_mesh("side", {0.9, -0.9, 0.0}, {1.4, -0.4, 1.6}, 3));
    s->casters.push_back(box_mesh("far", {-1.8, 0.8, 0.2}, {-1.2, 1.4, 2.2}, 4));
    s->build();
    const FrameBuffers fb = render_sw(s->list);
    // The shading's by-products as far as the frame shows them: fb.shadow is `lost` where
    // darkened, so these give back the same shadow channel.
    ShadowShading shading;
    shading.lost = fb.shadow;
    shading.darkened = Image<std::uint8_t>(fb.shadow.width, fb.shadow.height, 1, 0);
    for (std::size_t i = 0; i < fb.shadow.pixels.size(); ++i)
      shading.darkened.pixels[i] = fb.shadow.pixels[i] != 0;
    RenderOptions o;
    o.channels = kChannelShadow;
    FrameBuffers out[3];
    const int threads[3] = {1, 2, 8};
    for (int k = 0; k < 3; ++k) {
      o.threads = threads[k];
      finish_shadow_channels(s->list, o, fb.depth, fb.instance, shading, out[k]);
    }
    CHECK(out[0].shadow.pixels == fb.shadow.pixels);
    CHECK(out[0].shadow_instance.pixels == fb.shadow_instance.pixels);
    CHECK(out[1].shadow_instance.pixels == out[0].shadow_instance.pixels);
    CHECK(out[2].shadow_instance.pixels == out[0].shadow_instance.pixels);
    // Where the ray cast blocks exactly the shadow channel's lights, the reference ray cast over
    // the same lights must name the same caster.
    int compared = 0, multi = 0;
    bool seen[5] = {};
    for (int y = 0; y < fb.depth.height; ++y)
      for (int x = 0; x < fb.depth.width; ++x) {
        const std::uint16_t m = fb.shadow.at(x, y);
        const float z = fb.depth.at(x, y);
        if (m == 0 || !std::isfinite(z)) continue;
        std::uint16_t id = 0;
        const std::uint16_t ray =
            ray_cast_shadow(s->volumes, back_project(s->camera, x, y, z), &id);
        if (ray != m) continue;
        ++compared;
        multi += (m & (m - 1)) != 0;
        if (id < 5) seen[id] = true;
        CHECK(out[0].shadow_instance.at(x, y) == id);
      }
    MESSAGE("compared " << compared << " pixels, " << multi << " with several blocked lights");
    CHECK(compared > 1000);
    CHECK(multi > 100);
    for (int id = 1; id <= 4; ++id) CHECK(seen[id]);
  }

  TEST_CASE("ray cast self-hits a grazing light-facing facet when the point lies below its plane") {
    // The bench's 5 disagreements far from silhouette edges (docs/shadows.md): the surface point,
    // back-projected from float depth, lies a fraction of a micrometre below its own facet,
    // which faces the light at a grazing cosine c; the segment to the light crosses the facet's
    // plane from below after about delta / c, and when that exceeds kShadowRayOffset the ray
    // cast reports shadow where the stencil (front cap = the facet) says lit.
    auto s = floor_scene();
    const double c = 5.0e-5;  // cosine between the top face's normal and the light direction
    const double reach = 10.0;
    s->scene.lights.push_back(light({reach, 0.0, 1.0 + reach * c}, glm::vec3(20.0f)));
    s->casters.push_back(box_mesh("box", {-0.5, -0.5, 0.5}, {0.5, 0.5, 1.0}, 1));
    s->build();
    REQUIRE(s->volumes.drawn[0].size() == 1);
    for (const double delta : {0.0, 5.0e-8, 3.0e-7, 4.0e-7}) {
      const glm::dvec3 p(0.0, 0.0, 1.0 - delta);
      std::uint16_t id = 0;
      const std::uint16_t ray = ray_cast_shadow(s->volumes, p, &id);
      // Where the segment crosses z = 1 (metres from p).
      const glm::dvec3 d = glm::dvec3(s->scene.lights[0].position) - p;
      const double cross = delta / d.z * glm::length(d);
      const bool self_hit = cross > kShadowRayOffset;
      MESSAGE("delta " << delta * 1e6 << " um: crossing at " << cross * 1e3 << " mm, ray "
                       << std::string(ray ? "shadow" : "lit"));
      CHECK(ray == (self_hit ? 1 : 0));
      CHECK(id == (self_hit ? 1 : 0));
    }
  }

  TEST_CASE("labels: a person's shadow from a faint light is in the mask but not labelled") {
    auto s = floor_scene();
    // Light 0 is strong, light 1 five hundred times fainter; the box shadows the floor from
    // each of them in a different place.
    s->scene.lights.push_back(light({-3.0, 0.0, 4.0}, glm::vec3(20.0f)));
    s->scene.lights.push_back(light({3.0, 0.0, 4.0}, glm::vec3(0.04f)));
    s->casters.push_back(box_mesh("box", {-0.4, -0.4, 0.0}, {0.4, 0.4, 1.6}, 3));
    s->build();
    const FrameBuffers fb = render_sw(s->list);
    int strong = 0, faint = 0;
    for (std::size_t i = 0; i < fb.shadow.pixels.size(); ++i) {
      if (fb.instance.pixels[i] != 0) {
        CHECK(fb.labels.pixels[i] == 255);
        continue;
      }
      const std::uint16_t m = fb.shadow_stencil.pixels[i];
      if (m & 1u) {
        ++strong;
        CHECK(fb.labels.pixels[i] == 50);
        CHECK(fb.shadow.pixels[i] == m);
      } else if (m == 2u) {
        ++faint;
        CHECK(fb.labels.pixels[i] == 0);
        CHECK(fb.shadow.pixels[i] == 0);  // lost, but not visibly darker
      } else {
        CHECK(fb.labels.pixels[i] == 0);
        CHECK(fb.shadow.pixels[i] == 0);
      }
    }
    CHECK(strong > 50);
    CHECK(faint > 50);
    // The faint shadow does not change the 8-bit colour there, the strong one does: the label
    // follows what the image shows.
    auto lit = floor_scene();
    lit->scene.lights = s->scene.lights;
    lit->list = make_draw_list(lit->scene, lit->statics, {}, {}, lit->camera);
    const FrameBuffers empty = render_sw(lit->list, kChannelRgb);
    int faint_changed = 0, strong_changed = 0;
    for (std::size_t i = 0; i < fb.shadow.pixels.size(); ++i) {
      if (fb.instance.pixels[i] != 0) continue;
      bool changed = false;
      for (int c = 0; c < 3; ++c)
        changed |= fb.rgb.pixels[3 * i + c] != empty.rgb.pixels[3 * i + c];
      if (fb.shadow_stencil.pixels[i] == 2u) faint_changed += changed;
      if (fb.shadow_stencil.pixels[i] & 1u) strong_changed += changed;
    }
    CHECK(faint_changed <= faint / 10);
    CHECK(strong_changed == strong);
  }

  TEST_CASE("labels: boundary band and region of interest") {
    auto s = floor_scene();
    s->scene.lights.push_back(light({1.5, 1.0, 5.0}, glm::vec3(20.0f)));
    s->casters.push_back(box_mesh("box", {-0.5, -0.5, 0.6}, {0.5, 0.5, 1.4}, 7));
    s->build();
    RenderOptions o;
    o.channels = kChannelLabels;
    o.label_boundary_band = true;
    o.roi_rect = {10, 10, 100, 80};
    const FrameBuffers fb = make_software_renderer()->render(s->list, o);
    REQUIRE(!fb.labels.empty());
    CHECK(fb.instance.empty());
    int band = 0;
    for (int y = 0; y < fb.labels.height; ++y)
      for (int x = 0; x < fb.labels.width; ++x) {
        const bool inside = x >= 10 && x < 100 && y >= 10 && y < 80;
        if (!inside) CHECK(fb.labels.at(x, y) == 85);
        band += fb.labels.at(x, y) == 170;
      }
    CHECK(band > 0);
  }

#if SYNMOV_SHADOWS_HAVE_CHARACTERS
  TEST_CASE("procedural people are accepted as casters and their shadows agree with ray casts") {
    auto s = floor_scene(240, 180);
    s->scene.lights.push_back(light({2.0, -1.0, 3.0}, glm::vec3(15.0f, 12.0f, 10.0f)));
    s->scene.lights.push_back(light({-3.0, 2.0, 3.0}, glm::vec3(6.0f, 8.0f, 12.0f)));
    s->materials.clear();
    for (std::uint16_t id = 1; id <= 2; ++id) {
      const CharacterModel model = build_procedural_person(draw_person_params(5, id));
      Animator a(model);
      CharacterInput in;
      in.position = glm::dvec3(id == 1 ? -0.6 : 0.8, 0.5 * id, 0.0);
      in.velocity = glm::dvec2(0.8, 0.3);
      in.heading = 0.4 * id;
      a.reset(in);
      for (int k = 0; k < 10; ++k) a.step(in, 0.04);
      append_pose(pose_person(model, a.state(), id), s->casters, s->materials);
    }
    s->camera.look_at({0.5, -4.5, 2.2}, {0, 1, 0.6});
    REQUIRE_NOTHROW(s->build());
    CHECK(s->volumes.stats.casters == int(s->casters.size()));
    const FrameBuffers fb = render_sw(s->list);
    check_agreement(*s, fb, 200);
  }
#endif

#if SYNMOV_SHADOWS_HAVE_GL
  TEST_CASE("software and GL give the same stencil masks, shadow ids, labels and RGB") {
    auto gl = make_gl_renderer();
    auto sw = make_software_renderer();
    for (int variant = 0; variant < 3; ++variant) {
      auto s = floor_scene(200, 150);
      // Lights dim enough that the floor does not saturate: a shadow there is visibly darker.
      s->scene.lights.push_back(light({-2.0, 0.0, 5.0}, glm::vec3(4.0f, 1.0f, 1.0f)));
      s->scene.lights.push_back(light({2.0, 1.0, 4.0}, glm::vec3(1.0f, 4.0f, 1.0f)));
      s->casters.push_back(box_mesh("a", {-0.4, -0.4, 1.0}, {0.4, 0.4, 1.8}, 1));
      s->casters.push_back(box_mesh("b", {1.0, -1.0, 0.0}, {1.5, -0.5, 2.0}, 2));
      if (variant == 1) s->camera.look_at({0, -1, 1.2}, {0, 3, 0});  // inside a volume
      if (variant == 2) s->casters.push_back(box_mesh("c", {-0.3, -8, 2}, {0.3, 1, 2.4}, 3));
      s->build();
      RenderOptions o;
      o.channels = kShadowAll | kChannelObject;
      const FrameBuffers a = sw->render(s->list, o);
      const FrameBuffers b = gl->render(s->list, o);
      CAPTURE(variant);
      CHECK(a.window_depth.pixels == b.window_depth.pixels);
      CHECK(a.instance.pixels == b.instance.pixels);
      CHECK(a.shadow_stencil.pixels == b.shadow_stencil.pixels);
      CHECK(a.shadow.pixels == b.shadow.pixels);
      CHECK(a.shadow_instance.pixels == b.shadow_instance.pixels);
      CHECK(a.labels.pixels == b.labels.pixels);
      CHECK(a.rgb.pixels == b.rgb.pixels);
      std::int64_t shadowed = 0;
      for (std::uint16_t m : a.shadow.pixels) shadowed += m != 0;
      CHECK(shadowed > 100);
    }
  }
#endif
}
