// world/ light: the bake seen through the renderers. A sealed room is black, culling changes no
// pixel, and the shadow label agrees with the pixels of the same frame with nobody in it (what a
// user checks: render twice and compare).
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdio>

#include <synmov/raster.h>
#include <synmov/world.h>
#ifdef SYNMOV_TEST_HAVE_GL
#include <synmov/gl_backend.h>
#endif

namespace {

// Two rooms side by side sharing a wall with no door: "lit" has a lamp, "sealed" none, and
// there is no ambient light. A camera in the sealed room looks at its floor and walls.
constexpr const char* kSealedScene = R"({
  "name": "sealed", "seed": 3, "ambient": [0, 0, 0],
  "floor_plan": {"wall_height": 3.0, "wall_thickness": 0.2,
    "rooms": [{"id": "lit", "polygon": [[0, 0], [6, 0], [6, 5], [0, 5]]},
              {"id": "sealed", "polygon": [[6, 0], [12, 0], [12, 5], [6, 5]]}],
    "doors": [{"id": "out", "at": [3, 0], "width": 1.2, "height": 2.2}]},
  "exhibits": [],
  "lights": [{"id": "lamp", "position": [5.5, 2.5, 2.8], "intensity": [3, 3, 3],
              "attenuation": [1, 0.1, 0.02], "radius": 30}],
  "cameras": [{"id": "inside", "width": 96, "height": 72, "position": [11.5, 4.5, 2.6],
               "look_at": [6.5, 0.5, 0.0], "hfov_deg": 90},
              {"id": "next_door", "width": 96, "height": 72, "position": [0.5, 4.5, 2.6],
               "look_at": [5.5, 0.5, 0.0], "hfov_deg": 90}]
})";

synmov::WorldOptions test_world_options(bool cull = true) {
  synmov::WorldOptions o;
  o.people = true;
  o.threads = 2;
  o.cull = cull;
  return o;
}

// Linear value range [lo, hi] that an sRGB byte can stand for (the neighbouring bytes' decodes
// bound it: wider than the exact encode interval, so a check with it never fails on rounding).
double lin_lo(std::uint8_t b) {
  return b == 0 ? 0.0 : synmov::srgb8_to_linear(std::uint8_t(b - 1));
}
double lin_hi(std::uint8_t b) {
  return b == 255 ? 1.0 : synmov::srgb8_to_linear(std::uint8_t(b + 1));
}

}  // namespace

TEST_SUITE("world") {
  TEST_CASE("a sealed room with no lamp is black, and the lit room next to it is not") {
    const synmov::Scene scene = synmov::parse_scene(kSealedScene, "sealed.json");
    synmov::World world(scene, test_world_options());
    REQUIRE(world.light_baked());
    auto r = synmov::make_software_renderer();
    synmov::RenderOptions ro;
    ro.channels = synmov::kChannelRgb | synmov::kChannelDepth;
    const synmov::FrameBuffers in = world.render(*r, 0, *scene.find_camera("inside"), ro);
    int drawn = 0, lit = 0;
    for (int y = 0; y < in.depth.height; ++y)
      for (int x = 0; x < in.depth.width; ++x) {
        if (!std::isfinite(in.depth.at(x, y))) continue;
        ++drawn;
        for (int c = 0; c < 3; ++c)
          lit += in.rgb.pixels[(std::size_t(y) * in.rgb.width + x) * 3 + c] != 0;
      }
    CHECK(drawn == in.depth.width * in.depth.height);
    CHECK(lit == 0);
    const synmov::FrameBuffers next = world.render(*r, 0, *scene.find_camera("next_door"), ro);
    int bright = 0;
    for (std::uint8_t v : next.rgb.pixels) bright += v > 20;
    CHECK(bright > int(next.rgb.pixels.size()) / 2);
#ifdef SYNMOV_TEST_HAVE_GL
    auto gl = synmov::make_gl_renderer();
    const synmov::FrameBuffers g = world.render(*gl, 0, *scene.find_camera("inside"), ro);
    CHECK(std::count(g.rgb.pixels.begin(), g.rgb.pixels.end(), 0) == long(g.rgb.pixels.size()));
#endif
  }

  TEST_CASE("a camera sees its own room and the rooms behind the doors in its view") {
    synmov::World world(synmov::builtin_museum(), test_world_options());
    const synmov::Scene& s = world.scene();
    auto room = [&](const char* id) {
      for (std::size_t i = 0; i < s.plan.rooms.size(); ++i)
        if (s.plan.rooms[i].id == id) return int(i);
      return -1;
    };
    const auto ent = world.visible_rooms(*s.find_camera("cam_entrance"));
    CHECK(ent[room("entrance")] == 1);
    const auto egypt = world.visible_rooms(*s.find_camera("cam_egypt"));
    CHECK(egypt[room("egypt")] == 1);
    CHECK(egypt[room("modern")] == 1);  // through the door in view
    int seen_ent = 0, seen_egypt = 0;
    for (auto v : ent) seen_ent += v;
    for (auto v : egypt) seen_egypt += v;
    CHECK(seen_ent < int(ent.size()));
    CHECK(seen_egypt < int(egypt.size()));
    synmov::World all(synmov::builtin_museum(), test_world_options(false));
    for (auto v : all.visible_rooms(*s.find_camera("cam_egypt"))) CHECK(v == 1);
  }

  TEST_CASE("culled and unculled frames are identical on every channel") {
    synmov::World culled(synmov::builtin_museum(), test_world_options(true));
    synmov::World unculled(synmov::builtin_museum(), test_world_options(false));
    auto r = synmov::make_software_renderer();
    synmov::RenderOptions ro;
    ro.channels = synmov::kAllChannels;
    ro.threads = 2;
    for (const char* id : {"cam_entrance", "cam_egypt"}) {
      const synmov::Camera cam = culled.scene().find_camera(id)->resized(128, 96);
      const synmov::FrameBuffers a = culled.render(*r, 300, cam, ro);
      const synmov::FrameBuffers b = unculled.render(*r, 300, cam, ro);
      CHECK(a.rgb.pixels == b.rgb.pixels);
      CHECK(a.depth.pixels == b.depth.pixels);
      CHECK(a.instance.pixels == b.instance.pixels);
      CHECK(a.object.pixels == b.object.pixels);
      CHECK(a.shadow.pixels == b.shadow.pixels);
      CHECK(a.shadow_instance.pixels == b.shadow_instance.pixels);
      CHECK(a.labels.pixels == b.labels.pixels);
    }
  }

  TEST_CASE("shadow labels agree with the pixels of the same frame with nobody in it") {
    // The user's check: render the frame, render it again without the people, and compare.
    // Every pixel labelled 50 must have lost at least 10 % of its light, and every pixel
    // (outside people) that lost more than 10 % must be 50; up to the sRGB rounding of both.
    synmov::World world(synmov::builtin_museum(), test_world_options());
    auto r = synmov::make_software_renderer();
    synmov::RenderOptions ro;
    ro.channels = synmov::kChannelRgb | synmov::kChannelInstance | synmov::kChannelLabels |
                  synmov::kChannelShadow;
    ro.threads = 2;
    long labelled = 0, labelled_dark = 0, dark = 0, dark_labelled = 0, violations = 0;
    for (int frame : {800, 2300})
      for (const synmov::Camera& full : world.scene().cameras) {
        const synmov::Camera cam = full.resized(320, 240);
        const synmov::FrameContent people = world.people_at(frame);
        const synmov::FrameBuffers with = world.render(*r, people, cam, ro);
        synmov::FrameContent nobody = people;
        nobody.dynamic.clear();
        const synmov::FrameBuffers without = world.render(*r, nobody, cam, ro);
        for (int y = 0; y < cam.height; ++y)
          for (int x = 0; x < cam.width; ++x) {
            if (with.instance.at(x, y) != 0) continue;
            const std::size_t i = (std::size_t(y) * cam.width + x) * 3;
            double s_lo = 0, s_hi = 0, f_lo = 0, f_hi = 0;
            for (int c = 0; c < 3; ++c) {
              s_lo += lin_lo(with.rgb.pixels[i + c]);
              s_hi += lin_hi(with.rgb.pixels[i + c]);
              f_lo += lin_lo(without.rgb.pixels[i + c]);
              f_hi += lin_hi(without.rgb.pixels[i + c]);
            }
            const bool is50 = with.labels.at(x, y) == 50;
            // Darker beyond any rounding: even the brightest reading of the shadowed pixel is
            // below 90 % of the darkest reading of the free one.
            const bool surely_dark = f_lo > 0 && s_hi < synmov::kShadowKeepShare * f_lo;
            const bool maybe_dark = s_lo <= synmov::kShadowKeepShare * f_hi;
            labelled += is50;
            labelled_dark += is50 && maybe_dark;
            dark += surely_dark;
            dark_labelled += surely_dark && is50;
            if ((is50 && !maybe_dark) || (surely_dark && !is50)) ++violations;
            // The shadow channel is non-zero exactly where the label is 50 (outside people).
            if ((with.shadow.at(x, y) != 0) != is50) ++violations;
          }
      }
    std::printf(
        "labels vs pixels: %ld labelled 50, %ld of them darker by >= 10 %%; %ld pixels "
        "surely darker by > 10 %%, %ld of them labelled 50\n",
        labelled, labelled_dark, dark, dark_labelled);
    CHECK(labelled > 100);
    CHECK(violations == 0);
    CHECK(labelled_dark == labelled);
    CHECK(dark_labelled == dark);
  }
}
