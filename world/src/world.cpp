// The frame at time t: people stepped forward frame by frame, then the camera's draw list and
// shadow volumes (docs/shadows.md). Moved here from the command line so that it exists once.
#include "synmov/world.h"

#include <cstdint>

#include "synmov/characters.h"
#ifdef SYNMOV_WORLD_HAVE_CROWD
#include "synmov/crowd.h"
#endif

namespace synmov {

// The simulation state of `frame`; rebuilt from frame 0 when an earlier frame is asked for.
struct World::People {
  int frame = -1;  ///< frame the state below describes; -1 = not started
#ifdef SYNMOV_WORLD_HAVE_CROWD
  std::unique_ptr<crowd::CrowdSimulation> crowd;
#endif
  std::vector<CharacterModel> models;  ///< one per placement
  std::vector<Animator> animators;
  std::vector<std::uint16_t> ids;
};

namespace {

CharacterInput placement_input(const PersonPlacement& p, double time) {
  CharacterInput in;
  const glm::dvec2 at = p.at + p.velocity * time;
  in.position = glm::dvec3(at, 0.0);
  in.velocity = p.velocity;
  in.heading = p.heading;
  return in;
}

}  // namespace

World::World(const Scene& scene, WorldOptions options)
    : scene_(scene), options_(options), statics_(build_static_geometry(scene_)) {}

World::~World() = default;

bool World::visitor_groups_simulated() const {
#ifdef SYNMOV_WORLD_HAVE_CROWD
  return true;
#else
  return scene_.groups.empty();
#endif
}

FrameContent World::people_at(int frame) {
  SYNMOV_INVARIANT(frame >= 0, "frame_index_non_negative");
  FrameContent c;
  c.frame = frame;
  c.time = frame / scene_.fps;
  if (!options_.people) return c;
  const double dt = 1.0 / scene_.fps;
  if (!people_ || people_->frame > frame) {
    people_ = std::make_unique<People>();
    std::uint16_t next_id = 1;
#ifdef SYNMOV_WORLD_HAVE_CROWD
    if (!scene_.groups.empty()) {
      crowd::SimulationOptions so;
      so.threads = options_.threads;
      people_->crowd = std::make_unique<crowd::CrowdSimulation>(scene_, &statics_, so);
    }
#endif
    // Placed people's ids follow the crowd's whether or not the crowd is simulated, so they do
    // not depend on the build.
    for (const VisitorGroup& g : scene_.groups) next_id = std::uint16_t(next_id + g.size);
    people_->models.reserve(scene_.people.size());
    for (std::size_t i = 0; i < scene_.people.size(); ++i) {
      const std::uint16_t id = std::uint16_t(next_id + i);
      people_->models.push_back(build_procedural_person(draw_person_params(scene_.seed, id)));
      people_->ids.push_back(id);
    }
    // Animators keep a reference to their model: made after `models` stops growing.
    for (std::size_t i = 0; i < scene_.people.size(); ++i) {
      people_->animators.emplace_back(people_->models[i]);
      people_->animators.back().reset(placement_input(scene_.people[i], 0.0));
    }
    people_->frame = 0;
  }
  while (people_->frame < frame) {
    ++people_->frame;
#ifdef SYNMOV_WORLD_HAVE_CROWD
    if (people_->crowd) people_->crowd->step(dt);
#endif
    for (std::size_t i = 0; i < people_->animators.size(); ++i)
      people_->animators[i].step(placement_input(scene_.people[i], people_->frame * dt), dt);
  }
#ifdef SYNMOV_WORLD_HAVE_CROWD
  if (people_->crowd) people_->crowd->posed_meshes(c.dynamic, c.dynamic_materials);
#endif
  for (std::size_t i = 0; i < people_->animators.size(); ++i)
    append_pose(pose_person(people_->models[i], people_->animators[i].state(), people_->ids[i]),
                c.dynamic, c.dynamic_materials);
  return c;
}

DrawList World::draw_list(const FrameContent& content, const Camera& camera) const {
  return make_draw_list(scene_, statics_, content.dynamic, content.dynamic_materials, camera);
}

ShadowVolumes World::shadow_volumes(const FrameContent& content, const DrawList& list,
                                    const Camera& camera) const {
  return build_shadow_volumes(content.dynamic, list.lights, camera);
}

FrameBuffers World::render(Renderer& renderer, const FrameContent& content, const Camera& camera,
                           const RenderOptions& options) const {
  DrawList list = draw_list(content, camera);
  // No shadow work when no requested channel shows shadows.
  ShadowVolumes shadows;
  if (options.channels & (kChannelRgb | kChannelShadow | kChannelLabels)) {
    shadows = shadow_volumes(content, list, camera);
    list.shadows = &shadows;
  }
  return renderer.render(list, options);
}

FrameBuffers World::render(Renderer& renderer, int frame, const Camera& camera,
                           const RenderOptions& options) {
  return render(renderer, people_at(frame), camera, options);
}

}  // namespace synmov
