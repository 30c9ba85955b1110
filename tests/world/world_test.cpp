// world/: frames do not depend on the order they are asked for in; the one-call render is the
// parts put together.
#include <doctest/doctest.h>

#include <set>

#include <synmov/raster.h>
#include <synmov/world.h>

namespace {

std::vector<glm::vec3> all_positions(const synmov::FrameContent& c) {
  std::vector<glm::vec3> p;
  for (const synmov::Mesh& m : c.dynamic) p.insert(p.end(), m.positions.begin(), m.positions.end());
  return p;
}

}  // namespace

TEST_SUITE("world") {
  TEST_CASE("a frame is the same reached forward, again, or after a restart from an earlier one") {
    synmov::World world(synmov::builtin_museum());
    const synmov::FrameContent a = world.people_at(40);
    CHECK(a.time == doctest::Approx(40 / world.scene().fps));
    const synmov::FrameContent again = world.people_at(40);  // no step
    world.people_at(60);
    const synmov::FrameContent back = world.people_at(40);  // restarts from frame 0
    CHECK(all_positions(again) == all_positions(a));
    CHECK(all_positions(back) == all_positions(a));
    synmov::World fresh(synmov::builtin_museum(), {true, 3});  // threads do not matter
    CHECK(all_positions(fresh.people_at(40)) == all_positions(a));
  }

  TEST_CASE("people have stable unique ids: crowd members first, then placed people") {
    synmov::World world(synmov::builtin_museum());
    int members = 0;
    for (const synmov::VisitorGroup& g : world.scene().groups) members += g.size;
    std::set<std::uint16_t> ids;
    for (const synmov::Mesh& m : world.people_at(0).dynamic) ids.insert(m.instance_id);
    REQUIRE(!ids.empty());
    CHECK(*ids.begin() >= 1);
    CHECK(*ids.rbegin() == members + int(world.scene().people.size()));
    synmov::World statics_only(synmov::builtin_museum(), {false, 1});
    CHECK(statics_only.people_at(10).dynamic.empty());
  }

  TEST_CASE("render(frame) is draw_list and shadow_volumes of people_at(frame)") {
    synmov::World world(synmov::builtin_museum());
    const synmov::Camera cam = world.scene().cameras.front().resized(96, 72);
    auto r = synmov::make_software_renderer();
    synmov::RenderOptions opts;
    opts.channels = synmov::kChannelRgb | synmov::kChannelInstance | synmov::kChannelShadow;
    const synmov::FrameBuffers one = world.render(*r, 25, cam, opts);
    const synmov::FrameContent c = world.people_at(25);
    synmov::DrawList list = world.draw_list(c, cam);
    const synmov::ShadowVolumes sv = world.shadow_volumes(c, list, cam);
    list.shadows = &sv;
    const synmov::FrameBuffers parts = r->render(list, opts);
    CHECK(one.rgb.pixels == parts.rgb.pixels);
    CHECK(one.instance.pixels == parts.instance.pixels);
    CHECK(one.shadow.pixels == parts.shadow.pixels);
  }
}
