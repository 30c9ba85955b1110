// Kinematic people (issue 17: the scene's placed people, walking their routes or driven by a
// client): the crowd does not move them, visitors do not walk through them and their bodies
// block visibility rays.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "crowd_test_util.h"

using namespace synmov::crowd;

namespace {

// How far a visitor's disc may reach into a kinematic person's: the contact limits cut every
// move to the gap, so only rounding and the relaxation of a crowd pressing from behind remain;
// 2 cm of a 0.5 m pair (4%), m.
constexpr double kKinematicOverlapTolerance = 0.02;

// A group of four walking east along a 20 x 3 m corridor towards a leader at its far end, with
// a kinematic person standing in the middle of their path.
std::unique_ptr<CrowdCore> group_through_person(KinematicPerson person) {
  auto map = crowd_test::make_map(crowd_test::corridor(20, 3));
  auto core = std::make_unique<CrowdCore>(map, nullptr, CrowdParams{}, 11);
  const int g = core->add_group({19, 1.5});
  for (int k = 0; k < 4; ++k)
    core->add_agent({1.0 + 0.6 * (k / 2), 1.2 + 0.6 * (k % 2)}, {0, 0}, g, 1.2);
  core->set_kinematic_people(std::span<const KinematicPerson>(&person, 1));
  return core;
}

}  // namespace

TEST_SUITE("crowd") {
  TEST_CASE("a visitor group whose path crosses a standing kinematic person never overlaps it") {
    KinematicPerson guard;
    guard.id = 90;
    guard.position = {10, 1.5};
    guard.radius = 0.25;
    auto core = group_through_person(guard);
    const double r = core->params().radius;
    double min_gap = std::numeric_limits<double>::infinity();
    for (int s = 0; s < 750; ++s) {  // 30 s at 25 fps
      core->step(0.04);
      const auto& A = core->agents();
      for (std::size_t i = 0; i < A.size(); ++i) {
        const double d = std::hypot(A.x[i] - guard.position.x, A.y[i] - guard.position.y);
        min_gap = std::min(min_gap, d - (r + guard.radius));
      }
    }
    CHECK(min_gap >= -kKinematicOverlapTolerance);
    // They came close (the person was in their way) and all got past it.
    CHECK(min_gap < 0.5);
    for (std::size_t i = 0; i < core->agents().size(); ++i) CHECK(core->agents().x[i] > 12.0);
    // The crowd did not move the person.
    CHECK(core->kinematic_people()[0].position == guard.position);
  }

  TEST_CASE("without the kinematic person the same group walks through its place") {
    // The check above can fail: the group's path does cross the person's disc.
    KinematicPerson far;
    far.id = 90;
    far.position = {100, 100};
    auto core = group_through_person(far);
    const double r = core->params().radius;
    double min_gap = std::numeric_limits<double>::infinity();
    for (int s = 0; s < 750; ++s) {
      core->step(0.04);
      const auto& A = core->agents();
      for (std::size_t i = 0; i < A.size(); ++i)
        min_gap = std::min(min_gap, std::hypot(A.x[i] - 10.0, A.y[i] - 1.5) - (r + 0.25));
    }
    CHECK(min_gap < -kKinematicOverlapTolerance);
  }

  TEST_CASE("a kinematic person blocks a visibility ray between two visitors") {
    auto map = crowd_test::make_map(crowd_test::corridor(20, 3));
    CrowdCore core(map, nullptr, CrowdParams{}, 3);
    const glm::dvec2 a{2, 1.5}, b{5.5, 1.5};  // 3.5 m: within flock_range
    CHECK(core.sight_clear(a, b));
    KinematicPerson p;
    p.id = 91;
    p.position = {3.75, 1.6};
    p.radius = 0.25;
    core.set_kinematic_people(std::span<const KinematicPerson>(&p, 1));
    CHECK_FALSE(core.sight_clear(a, b));
    CHECK_FALSE(core.sight_clear(b, a));
    // Beside the line (farther than its radius) it hides nothing.
    CHECK(core.sight_clear(a + glm::dvec2(0, -0.5), b + glm::dvec2(0, -0.5)));

    // In the dynamics: two group mates at rest with the person between them do not see each
    // other, so no flocking pull; without it they are pulled together.
    auto mates_pull = [&](bool person) {
      CrowdParams P;
      P.leader_stiffness = 1e-6;  // the leader's pull negligible next to the flock pull
      CrowdCore c(map, nullptr, P, 3);
      const int g = c.add_group({5, 1.5});
      c.add_agent(a, {0, 0}, g, 1.0);
      c.add_agent(b, {0, 0}, g, 1.0);
      if (person) c.set_kinematic_people(std::span<const KinematicPerson>(&p, 1));
      c.step(0.04);
      return c.agents().ax[0];
    };
    CHECK(mates_pull(false) > 0.1);
    CHECK(std::abs(mates_pull(true)) < 1e-3);
  }

  TEST_CASE("crowds with a walking kinematic person are identical on 1 and 2 threads") {
    std::string hashes[2];
    for (int t = 0; t < 2; ++t) {
      KinematicPerson walker;
      walker.id = 92;
      walker.position = {18, 1.5};
      walker.velocity = {-1.0, 0.0};
      auto core = group_through_person(walker);
      for (int s = 0; s < 300; ++s) {
        core->set_kinematic_people(std::span<const KinematicPerson>(&walker, 1));
        core->step(0.04, t + 1);
        walker.position += walker.velocity * 0.04;
      }
      hashes[t] = core->state_hash();
    }
    CHECK(hashes[0] == hashes[1]);
  }

  TEST_CASE("bad kinematic people give clear errors and leave the set unchanged") {
    auto map = crowd_test::make_map(crowd_test::corridor(20, 3));
    CrowdCore core(map, nullptr, CrowdParams{}, 3);
    KinematicPerson ok;
    ok.id = 1;
    ok.position = {5, 1.5};
    core.set_kinematic_people(std::span<const KinematicPerson>(&ok, 1));
    KinematicPerson bad[2] = {ok, ok};
    bad[1].radius = 0;
    CHECK_THROWS_WITH_AS(core.set_kinematic_people(bad),
                         doctest::Contains("entry 1 (id 1): radius"), synmov::Error);
    bad[1].radius = 0.25;
    bad[1].velocity.x = std::nan("");
    CHECK_THROWS_WITH_AS(core.set_kinematic_people(bad), doctest::Contains("not finite"),
                         synmov::Error);
    CHECK(core.kinematic_people().size() == 1);
  }
}
