// Leaders from fields/ (see leader_source.h).
#include "leader_source.h"

#include <cmath>

#ifdef SYNMOV_CROWD_HAVE_FIELDS
#include "synmov/fields.h"
#endif

namespace synmov::crowd {

#ifdef SYNMOV_CROWD_HAVE_FIELDS

namespace {
// A leader within this many metres (field distance) beyond fields' stop distance of its
// dominant exhibit counts as standing there, m.
constexpr double kStandSlack = 0.05;
}  // namespace

struct LeaderSource::Impl {
  const Scene* scene;
  fields::InterestParams params;
  std::unique_ptr<fields::MuseumFields> fields;
  std::vector<std::unique_ptr<fields::Leader>> leaders;
};

LeaderSource::LeaderSource(const Scene& scene, double agent_radius)
    : impl_(std::make_unique<Impl>()) {
  impl_->scene = &scene;
  fields::GridOptions go;
  go.agent_radius = agent_radius;
  impl_->fields = std::make_unique<fields::MuseumFields>(scene, go);
  impl_->leaders.resize(scene.groups.size());
}

LeaderSource::~LeaderSource() = default;

void LeaderSource::validate_group(std::size_t g) const {
  const Scene& s = *impl_->scene;
  const VisitorGroup& grp = s.groups[g];
  const std::string who = s.source + ": /groups/" + std::to_string(g) + " ('" + grp.id + "')";
  const int door = impl_->fields->find_door(grp.entry_door);
  if (door < 0)
    throw SceneError(s.source, "/groups/" + std::to_string(g) + "/entry_door",
                     "unknown entry door '" + grp.entry_door + "'");
  const auto eta = fields::initial_interest(s, grp, impl_->params);
  const auto& gap = impl_->fields->grid().doors()[std::size_t(door)];
  const glm::dvec2 at =
      gap.centre + gap.inward * (gap.half_depth + 0.5 * impl_->fields->grid().cell_size());
  bool any = false;
  for (std::size_t i = 0; i < eta.size() && !any; ++i)
    if (eta[i] > impl_->params.done_threshold &&
        std::isfinite(impl_->fields->exhibit_field(i).distance_at(at)))
      any = true;
  if (!any)
    throw Error("crowd: " + who + " has no reachable exhibit of interest from door '" +
                grp.entry_door + "' (every exhibit it likes is unreachable or it likes none)");
}

Entrance LeaderSource::entrance(std::size_t g) const {
  const int door = impl_->fields->find_door(impl_->scene->groups[g].entry_door);
  SYNMOV_INVARIANT(door >= 0, "entry_door_known");
  const auto& gap = impl_->fields->grid().doors()[std::size_t(door)];
  Entrance e;
  e.centre = gap.centre;
  e.along = gap.along;
  e.inward = gap.inward;
  e.half_width = gap.half_width;
  return e;
}

void LeaderSource::start(std::size_t g) {
  impl_->leaders[g] = std::make_unique<fields::Leader>(*impl_->fields, *impl_->scene,
                                                       impl_->scene->groups[g], impl_->params);
}

void LeaderSource::step(std::size_t g, double dt) {
  impl_->leaders.at(g)->step(dt);
}

LeaderState LeaderSource::state(std::size_t g) const {
  const fields::Leader& l = *impl_->leaders.at(g);
  LeaderState s;
  s.position = l.position();
  s.left = l.mode() == fields::LeaderMode::Left;
  s.dominant = l.mode() == fields::LeaderMode::Visiting ? l.dominant() : -1;
  if (s.dominant >= 0) {
    const double d = impl_->fields->exhibit_field(std::size_t(s.dominant)).distance_at(s.position);
    s.standing = d <= impl_->params.stop_distance + kStandSlack;
    const Exhibit& ex = impl_->scene->exhibits[std::size_t(s.dominant)];
    const double z = ex.kind == ExhibitKind::Pedestal ? ex.height : ex.height;
    s.look_at = glm::dvec3(ex.at, z);
  }
  return s;
}

std::function<glm::dvec2(glm::dvec2)> LeaderSource::interest_gradient(std::size_t g) const {
  const fields::Leader& l = *impl_->leaders.at(g);
  if (l.mode() != fields::LeaderMode::Visiting || l.dominant() < 0) return {};
  const std::size_t i = std::size_t(l.dominant());
  const double eta = l.interest()[i];
  const fields::MuseumFields* f = impl_->fields.get();
  return [f, i, eta](glm::dvec2 p) { return f->interest_gradient(i, eta, p); };
}

bool LeaderSource::started(std::size_t g) const {
  return impl_->leaders.at(g) != nullptr;
}

void LeaderSource::save_state(BinaryWriter& w) const {
  w.u64(impl_->leaders.size());
  for (const auto& l : impl_->leaders) {
    w.boolean(l != nullptr);
    if (l) l->save_state(w);
  }
}

void LeaderSource::load_state(BinaryReader& r) {
  const std::size_t at = r.offset();
  const std::uint64_t n = r.u64("leader count");
  if (n != impl_->leaders.size())
    r.fail(std::to_string(n) + " leaders for a scene of " + std::to_string(impl_->leaders.size()) +
               " groups",
           at);
  for (std::size_t g = 0; g < impl_->leaders.size(); ++g) {
    impl_->leaders[g].reset();
    if (!r.boolean("leader started")) continue;
    start(g);
    impl_->leaders[g]->load_state(r);
  }
}

#else  // built without fields/

struct LeaderSource::Impl {};

LeaderSource::LeaderSource(const Scene&, double) {
  throw Error(
      "crowd: this build has no fields/ module, so visitor groups have no leaders "
      "(CrowdSimulation needs fields/; CrowdCore works without it)");
}
LeaderSource::~LeaderSource() = default;
void LeaderSource::validate_group(std::size_t) const {}
Entrance LeaderSource::entrance(std::size_t) const {
  return {};
}
void LeaderSource::start(std::size_t) {}
void LeaderSource::step(std::size_t, double) {}
LeaderState LeaderSource::state(std::size_t) const {
  return {};
}
std::function<glm::dvec2(glm::dvec2)> LeaderSource::interest_gradient(std::size_t) const {
  return {};
}
bool LeaderSource::started(std::size_t) const {
  return false;
}
void LeaderSource::save_state(BinaryWriter&) const {}
void LeaderSource::load_state(BinaryReader&) {}

#endif

}  // namespace synmov::crowd
