// The frame at time t: people stepped forward frame by frame, then the camera's draw list and
// shadow volumes (docs/shadows.md). Moved here from the command line so that it exists once.
#include "synmov/world.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "lens.h"
#include "people.h"
#ifdef SYNMOV_WORLD_HAVE_LIGHT
#include "synmov/light.h"
#endif

namespace synmov {

namespace {

CharacterInput placement_input(const PersonTrack& track, double time) {
  const TrackPose pose = track_pose(track, time);
  CharacterInput in;
  in.position = glm::dvec3(pose.position, 0.0);
  in.velocity = pose.velocity;
  in.heading = pose.heading;
  return in;
}

}  // namespace

struct World::Light {
#ifdef SYNMOV_WORLD_HAVE_LIGHT
  std::unique_ptr<LightBakeScene> dynamic;
#endif
};

World::World(const Scene& scene, WorldOptions options)
    : scene_(scene),
      options_(options),
      layout_(plan_layout(scene_)),
      statics_(build_static_geometry(scene_)),
      lens_(std::make_unique<Lens>()) {
  if (!(options_.texel_size >= 0.0) || !std::isfinite(options_.texel_size))
    throw Error("world: texel_size must be >= 0 metres (0 = no bake)");
#ifdef SYNMOV_WORLD_HAVE_LIGHT
  if (options_.texel_size > 0.0) {
    BakeOptions bo;
    bo.texel_size = options_.texel_size;
    bo.threads = options_.threads;
    const std::string dir =
        options_.bake_cache == "default" ? default_light_cache_dir() : options_.bake_cache;
    // The baked statics live once, in the LightBakeScene that also lights people.
    light_ = std::make_unique<Light>();
    light_->dynamic = std::make_unique<LightBakeScene>(
        scene_, bake_static_light_cached(scene_, statics_, bo, dir).geometry);
    statics_ = StaticGeometry{};
  }
#endif
  mesh_rooms_ = mesh_rooms(scene_, statics().meshes);
  // Placed people walk tracks routed on the plan (the scene's validation built the same ones).
  if (!scene_.people.empty()) {
    router_ = std::make_unique<PlanRouter>(scene_, kPlacedPersonRadius);
    tracks_ = person_tracks(scene_, *router_);
  }
}

const StaticGeometry& World::statics() const {
#ifdef SYNMOV_WORLD_HAVE_LIGHT
  if (light_) return light_->dynamic->geometry();
#endif
  return statics_;
}

World::~World() = default;

bool World::visitor_groups_simulated() const {
#ifdef SYNMOV_WORLD_HAVE_CROWD
  return true;
#else
  return scene_.groups.empty();
#endif
}

std::unique_ptr<World::People> World::start_people() const {
  auto people = std::make_unique<People>();
#ifdef SYNMOV_WORLD_HAVE_CROWD
  if (!scene_.groups.empty()) {
    crowd::SimulationOptions so;
    so.threads = options_.threads;
    people->crowd = std::make_unique<crowd::CrowdSimulation>(scene_, &statics(), so);
  }
#endif
  // Placed people's ids follow the crowd's whether or not the crowd is simulated, so they do
  // not depend on the build.
  people->models.reserve(scene_.people.size());
  for (std::size_t i = 0; i < scene_.people.size(); ++i) {
    const std::uint16_t id = std::uint16_t(scene_.placed_person_id(i));
    people->models.push_back(build_procedural_person(draw_person_params(scene_.seed, id)));
    people->ids.push_back(id);
  }
  // Animators keep a reference to their model: made after `models` stops growing.
  people->placed.resize(scene_.people.size());
  for (std::size_t i = 0; i < scene_.people.size(); ++i) {
    people->animators.emplace_back(people->models[i]);
    people->animators.back().reset(placement_input(tracks_[i], 0.0));
  }
  people->frame = 0;
  return people;
}

FrameContent World::people_at(int frame) {
  SYNMOV_INVARIANT(frame >= 0, "frame_index_non_negative");
  FrameContent c;
  c.frame = frame;
  c.time = frame / scene_.fps;
  if (!options_.people) return c;
  const double dt = 1.0 / scene_.fps;
  if (!people_ || people_->frame > frame) people_ = start_people();
  while (people_->frame < frame) {
    ++people_->frame;
    apply_commands(*people_);
#ifdef SYNMOV_WORLD_HAVE_CROWD
    if (people_->crowd) {
      drive_visitors(*people_);
      people_->crowd->step(dt);
    }
#endif
    for (std::size_t i = 0; i < people_->animators.size(); ++i) {
      advance_placed(*people_, i, dt);
      people_->animators[i].step(placed_input(*people_, i, people_->frame * dt), dt);
    }
  }
#ifdef SYNMOV_WORLD_HAVE_CROWD
  if (people_->crowd) {
    people_->crowd->posed_meshes(c.dynamic, c.dynamic_materials);
    for (const crowd::AgentView& v : people_->crowd->agents()) {
      PersonState p;
      p.id = std::uint16_t(v.id);
      p.role = PersonRole::Visitor;
      p.group = v.group;
      p.position = v.position;
      p.velocity = v.velocity;
      p.heading = v.heading;
      p.anim = v.anim_name;
      c.people.push_back(std::move(p));
    }
  }
#endif
  // Placed people's ids follow every visitor's, so the list stays sorted by id.
  for (std::size_t i = 0; i < people_->animators.size(); ++i) {
    const CharacterInput in = placed_input(*people_, i, c.time);
    PersonState p;
    p.id = people_->ids[i];
    p.role = PersonRole::Placed;
    p.placement = int(i);
    p.position = glm::dvec2(in.position);
    p.velocity = in.velocity;
    p.heading = in.heading;
    p.anim = std::string(anim_class_name(people_->animators[i].state().anim));
    c.people.push_back(std::move(p));
  }
  for (std::size_t i = 0; i < people_->animators.size(); ++i)
    append_pose(pose_person(people_->models[i], people_->animators[i].state(), people_->ids[i]),
                c.dynamic, c.dynamic_materials);
#ifdef SYNMOV_WORLD_HAVE_LIGHT
  // People are lit by the lights that reach them past the static geometry.
  if (light_)
    for (Mesh& m : c.dynamic) light_->dynamic->light_mesh(m);
#endif
  return c;
}

std::vector<std::uint8_t> World::visible_rooms(const Camera& camera) const {
  if (!options_.cull) return std::vector<std::uint8_t>(scene_.plan.rooms.size(), 1);
  return synmov::visible_rooms(scene_, layout_, camera);
}

DrawList World::draw_list(const FrameContent& content, const Camera& camera) const {
  // People in rooms the camera cannot see into are hidden by walls: they are not drawn, but they
  // still cast shadows (shadow_volumes takes every person).
  std::vector<std::uint8_t> statics_seen, people_seen;
  if (options_.cull) {
    const std::vector<std::uint8_t> rooms = visible_rooms(camera);
    statics_seen = meshes_seen(mesh_rooms_, rooms);
    people_seen = meshes_seen(mesh_rooms(scene_, content.dynamic), rooms);
  }
  return make_draw_list(scene_, statics(), content.dynamic, content.dynamic_materials, camera,
                        statics_seen, people_seen);
}

ShadowVolumes World::shadow_volumes(const FrameContent& content, const DrawList& list,
                                    const Camera& camera) const {
  ShadowCulling culling;
  if (options_.cull)
    culling.lights = needed_shadow_lights(list);
  else
    culling = ShadowCulling{false, false, 0xffffu};
  return build_shadow_volumes(content.dynamic, list.lights, camera, culling);
}

Camera World::raster_camera(const Camera& camera, int threads) const {
  if (!camera.has_distortion()) return camera;
  return lens_pinhole_camera(*lens_->get(camera, threads), camera);
}

FrameBuffers World::render(Renderer& renderer, const FrameContent& content, const Camera& camera,
                           const RenderOptions& options) const {
  // A distorted camera's list, culling and shadow volumes are those of its intermediate pinhole
  // camera, which sees every ray of the distorted image (docs/lens.md).
  const Camera raster = raster_camera(camera, options.threads);
  DrawList list = draw_list(content, raster);
  // No shadow work when no requested channel shows shadows.
  ShadowVolumes shadows;
  if (options.channels & (kChannelRgb | kChannelShadow | kChannelLabels)) {
    shadows = shadow_volumes(content, list, raster);
    list.shadows = &shadows;
  }
  return render_list(renderer, list, camera, options);
}

FrameBuffers World::render_list(Renderer& renderer, const DrawList& list, const Camera& camera,
                                const RenderOptions& options) const {
  // Without distortion the list is rendered as it is: the frame is bit for bit what it was
  // before lenses were applied (the golden checks hold it).
  if (!camera.has_distortion()) return renderer.render(list, options);
  const std::shared_ptr<const LensRemap> remap = lens_->get(camera, options.threads);
  SYNMOV_INVARIANT(list.width == remap->pinhole.width && list.height == remap->pinhole.height,
                   "lens_list_made_for_the_pinhole_camera");
  return remap_frame(*remap, renderer.render(list, lens_pinhole_options(options)), options);
}

std::vector<AmodalMask> World::amodal_masks(Renderer& renderer, const FrameContent& content,
                                            const Camera& camera, int threads) const {
  std::vector<AmodalMask> out;
  const std::vector<std::uint8_t> no_statics(statics().meshes.size(), 0);
  RenderOptions opts;
  opts.channels = kChannelInstance;
  opts.threads = threads;
  const Camera raster = raster_camera(camera, threads);
  for (const PersonState& p : content.people) {
    std::vector<std::uint8_t> drawn(content.dynamic.size(), 0);
    bool any = false;
    AmodalMask m;
    m.id = p.id;
    double bx0 = 1e300, by0 = 1e300, bx1 = -1e300, by1 = -1e300;
    for (std::size_t i = 0; i < content.dynamic.size(); ++i) {
      const Mesh& mesh = content.dynamic[i];
      if (mesh.instance_id != p.id) continue;
      drawn[i] = 1;
      any = true;
      for (const glm::vec3& v : mesh.positions) {
        const glm::dvec3 w(v);
        if (camera.to_camera(w).z <= camera.near) continue;
        const glm::dvec2 px = camera.project(w);
        bx0 = std::min(bx0, px.x);
        by0 = std::min(by0, px.y);
        bx1 = std::max(bx1, px.x);
        by1 = std::max(by1, px.y);
      }
    }
    if (!any || bx1 < bx0) continue;
    // A box wholly off the image covers no pixel: no render.
    if (bx1 + 0.5 < -0.5 || by1 + 0.5 < -0.5 || bx0 - 0.5 > camera.width - 0.5 ||
        by0 - 0.5 > camera.height - 0.5)
      continue;
    m.box = {bx0 - 0.5, by0 - 0.5, bx1 + 0.5, by1 + 0.5};
    const DrawList list = make_draw_list(scene_, statics(), content.dynamic,
                                         content.dynamic_materials, raster, no_statics, drawn);
    const FrameBuffers fb = render_list(renderer, list, camera, opts);
    int x0 = fb.instance.width, y0 = fb.instance.height, x1 = -1, y1 = -1;
    for (int y = 0; y < fb.instance.height; ++y)
      for (int x = 0; x < fb.instance.width; ++x)
        if (fb.instance.at(x, y) == p.id) {
          x0 = std::min(x0, x);
          y0 = std::min(y0, y);
          x1 = std::max(x1, x);
          y1 = std::max(y1, y);
        }
    if (x1 < 0) continue;
    m.x0 = x0;
    m.y0 = y0;
    m.mask = Image<std::uint8_t>(x1 - x0 + 1, y1 - y0 + 1, 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        if (fb.instance.at(x, y) == p.id) {
          m.mask.at(x - x0, y - y0) = 1;
          ++m.pixels;
        }
    out.push_back(std::move(m));
  }
  return out;
}

FrameBuffers World::render(Renderer& renderer, int frame, const Camera& camera,
                           const RenderOptions& options) {
  return render(renderer, people_at(frame), camera, options);
}

}  // namespace synmov
