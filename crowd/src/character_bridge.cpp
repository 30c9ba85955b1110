// Characters from characters/ (see character_bridge.h).
#include "character_bridge.h"

#include "synmov/base/detmath.h"
#include "synmov/crowd.h"

#include <cmath>

#ifdef SYNMOV_CROWD_HAVE_CHARACTERS
#include "synmov/characters.h"
#endif

namespace synmov::crowd {

#ifdef SYNMOV_CROWD_HAVE_CHARACTERS

namespace {
// Eyes above the person origin for look-at, as a share of the person's height, 1.
constexpr double kEyeShare = 0.93;

glm::dvec2 to_person_frame(glm::dvec2 v, double heading) {
  const double c = det::cos(heading), s = det::sin(heading);
  return {c * v.x + s * v.y, -s * v.x + c * v.y};
}
}  // namespace

struct CharacterBridge::Impl {
  std::uint64_t seed;
  bool animate;
  AnimatorConfig config;
  std::vector<AnimClass> cls;                           // by id - 1
  std::vector<std::unique_ptr<CharacterModel>> models;  // by id - 1 (animate only)
  std::vector<std::unique_ptr<Animator>> animators;
  std::vector<double> heights;
};

CharacterBridge::CharacterBridge(std::uint64_t seed, bool animate)
    : impl_(std::make_unique<Impl>()) {
  impl_->seed = seed;
  impl_->animate = animate;
}
CharacterBridge::~CharacterBridge() = default;

void CharacterBridge::add(std::uint32_t id, glm::dvec2 p, glm::dvec2 v, double heading) {
  Impl& m = *impl_;
  if (m.cls.size() < id) {
    m.cls.resize(id, AnimClass::Idle);
    m.models.resize(id);
    m.animators.resize(id);
    m.heights.resize(id, 1.75);
  }
  m.cls[id - 1] = select_class(to_person_frame(v, heading), AnimClass::Idle, m.config.selection);
  const PersonParams pp = draw_person_params(m.seed, id);
  m.heights[id - 1] = pp.height;
  if (m.animate) {
    m.models[id - 1] = std::make_unique<CharacterModel>(build_procedural_person(pp));
    m.animators[id - 1] = std::make_unique<Animator>(*m.models[id - 1], m.config);
    CharacterInput in;
    in.position = glm::dvec3(p, 0.0);
    in.velocity = v;
    in.heading = heading;
    m.animators[id - 1]->reset(in);
    m.cls[id - 1] = m.animators[id - 1]->state().anim;
  }
}

void CharacterBridge::update(std::uint32_t id, glm::dvec2 p, glm::dvec2 v, double heading,
                             const std::optional<glm::dvec3>& look, double dt,
                             const VisitorDrive* client) {
  Impl& m = *impl_;
  const std::size_t k = id - 1;
  if (m.animate) {
    CharacterInput in;
    in.position = glm::dvec3(p, 0.0);
    in.velocity = v;
    in.heading = heading;
    if (client && client->has_joints) {
      in.joints = joints_from_body_angles(client->torso_yaw, client->head_yaw, client->head_pitch);
    } else if (look) {
      const JointRotations* prev = &m.animators[k]->state().joints;
      in.joints = look_at(in.position, heading, *look, kEyeShare * m.heights[k],
                          m.config.torso_limits, m.config.head_limits, prev);
    }
    m.animators[k]->step(in, dt);
    m.cls[k] = m.animators[k]->state().anim;
  } else {
    m.cls[k] = select_class(to_person_frame(v, heading), m.cls[k], m.config.selection);
  }
}

void CharacterBridge::remove(std::uint32_t id) {
  Impl& m = *impl_;
  SYNMOV_INVARIANT(id >= 1 && id <= m.cls.size(), "removed_person_was_added");
  m.animators[id - 1].reset();  // the animator refers to the model: it goes first
  m.models[id - 1].reset();
}

int CharacterBridge::anim_class(std::uint32_t id) const {
  return int(impl_->cls.at(id - 1));
}
std::string CharacterBridge::anim_name(std::uint32_t id) const {
  return std::string(anim_class_name(impl_->cls.at(id - 1)));
}

void CharacterBridge::pose(const std::vector<std::uint32_t>& ids, std::vector<Mesh>& dynamic,
                           std::vector<Material>& materials) const {
  if (!impl_->animate) throw Error("crowd: posed meshes need SimulationOptions::animate = true");
  for (std::uint32_t id : ids) {
    if (id > 0xffff)
      throw Error("crowd: person id " + std::to_string(id) + " does not fit a 16-bit instance id");
    const Animator& a = *impl_->animators.at(id - 1);
    append_pose(pose_person(a.model(), a.state(), std::uint16_t(id), impl_->config), dynamic,
                materials);
  }
}

std::size_t CharacterBridge::size() const {
  return impl_->cls.size();
}

bool CharacterBridge::posable(std::uint32_t id) const {
  return id >= 1 && id <= impl_->animators.size() && impl_->animators[id - 1] != nullptr;
}

void CharacterBridge::save_state(BinaryWriter& w) const {
  const Impl& m = *impl_;
  w.u64(m.cls.size());
  for (std::size_t k = 0; k < m.cls.size(); ++k) {
    w.u8(std::uint8_t(m.cls[k]));
    w.boolean(m.animators[k] != nullptr);
    if (m.animators[k]) write_character_state(w, m.animators[k]->state());
  }
}

void CharacterBridge::load_state(BinaryReader& r, std::size_t people) {
  Impl& m = *impl_;
  const std::size_t at0 = r.offset();
  const std::size_t n = r.count("person count", 2);
  if (n != people)
    r.fail(std::to_string(n) + " people for a crowd of " + std::to_string(people) + " agents", at0);
  std::vector<AnimClass> cls(n);
  std::vector<std::unique_ptr<CharacterModel>> models(n);
  std::vector<std::unique_ptr<Animator>> animators(n);
  std::vector<double> heights(n);
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t at = r.offset();
    const std::uint8_t c = r.u8("animation class");
    if (c >= kAnimClassCount) r.fail("animation class " + std::to_string(c) + " is unknown", at);
    cls[k] = AnimClass(c);
    const PersonParams pp = draw_person_params(m.seed, std::uint64_t(k + 1));
    heights[k] = pp.height;
    at = r.offset();
    if (!r.boolean("person animated")) continue;
    if (!m.animate) r.fail("an animated person in a simulation without animation", at);
    const CharacterState state = read_character_state(r);
    models[k] = std::make_unique<CharacterModel>(build_procedural_person(pp));
    animators[k] = std::make_unique<Animator>(*models[k], m.config);
    try {
      animators[k]->restore(state);
    } catch (const Error& e) {
      r.fail(std::string("person ") + std::to_string(k + 1) + ": " + e.what(), at);
    }
  }
  m.cls = std::move(cls);
  m.animators.clear();  // animators refer to their models: they go first
  m.models = std::move(models);
  m.animators = std::move(animators);
  m.heights = std::move(heights);
}

#else  // built without characters/: speed thresholds only (0 idle, 1 walk, 2 run)

struct CharacterBridge::Impl {
  std::vector<int> cls;
};
CharacterBridge::CharacterBridge(std::uint64_t, bool) : impl_(std::make_unique<Impl>()) {}
CharacterBridge::~CharacterBridge() = default;
void CharacterBridge::add(std::uint32_t id, glm::dvec2, glm::dvec2, double) {
  if (impl_->cls.size() < id) impl_->cls.resize(id, 0);
}
void CharacterBridge::update(std::uint32_t id, glm::dvec2, glm::dvec2 v, double,
                             const std::optional<glm::dvec3>&, double, const VisitorDrive*) {
  const double s = std::sqrt(v.x * v.x + v.y * v.y);
  impl_->cls[id - 1] = s < 0.15 ? 0 : (s < 2.0 ? 1 : 2);
}
void CharacterBridge::remove(std::uint32_t) {}
int CharacterBridge::anim_class(std::uint32_t id) const {
  return impl_->cls.at(id - 1);
}
std::string CharacterBridge::anim_name(std::uint32_t id) const {
  static const char* names[] = {"idle", "walk", "run"};
  return names[impl_->cls.at(id - 1)];
}
void CharacterBridge::pose(const std::vector<std::uint32_t>&, std::vector<Mesh>&,
                           std::vector<Material>&) const {
  throw Error("crowd: this build has no characters/ module, so it cannot pose people");
}
std::size_t CharacterBridge::size() const {
  return impl_->cls.size();
}
bool CharacterBridge::posable(std::uint32_t) const {
  return false;
}
void CharacterBridge::save_state(BinaryWriter& w) const {
  w.u64(impl_->cls.size());
  for (int c : impl_->cls) w.u8(std::uint8_t(c));
}
void CharacterBridge::load_state(BinaryReader& r, std::size_t people) {
  const std::size_t at0 = r.offset();
  const std::size_t n = r.count("person count", 1);
  if (n != people)
    r.fail(std::to_string(n) + " people for a crowd of " + std::to_string(people) + " agents", at0);
  std::vector<int> cls(n);
  for (int& c : cls) {
    const std::size_t at = r.offset();
    c = r.u8("animation class");
    if (c > 2) r.fail("animation class " + std::to_string(c) + " is unknown", at);
  }
  impl_->cls = std::move(cls);
}

#endif

}  // namespace synmov::crowd
