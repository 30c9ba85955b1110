// Exact checkpoints of a World's people (docs/checkpoints.md): what is state is stored bit for
// bit (the crowd, its leaders and animators, the placed people's animators, the frame); what
// is derived from the scene (static geometry, rays, obstacle maps, interest fields, character
// models, ids) is rebuilt by the World that restores, exactly as the saving World built it.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "people.h"
#include "synmov/base/binary_io.h"
#include "synmov/render/image_io.h"

namespace synmov {

namespace {

constexpr char kMagic[8] = {'S', 'Y', 'N', 'M', 'O', 'V', 'C', 'K'};
constexpr std::size_t kHexLen = 64;  // a sha256 in hex

void put_scene(BinaryWriter& w, const Scene& s) {
  w.u64(s.seed);
  w.f64(s.fps);
  w.fvec3(s.ambient);
  w.f64(s.plan.wall_height);
  w.f64(s.plan.wall_thickness);
  w.vec(s.plan.rooms, [](BinaryWriter& o, const Room& r) {
    o.str(r.id);
    o.vec(r.polygon, [](BinaryWriter& o2, glm::dvec2 p) { o2.vec2(p); });
    o.fvec3(r.floor_albedo);
    o.fvec3(r.wall_albedo);
    o.fvec3(r.ceiling_albedo);
  });
  w.vec(s.plan.doors, [](BinaryWriter& o, const Door& d) {
    o.str(d.id);
    o.vec2(d.at);
    o.f64(d.width);
    o.f64(d.height);
  });
  w.vec(s.exhibits, [](BinaryWriter& o, const Exhibit& e) {
    o.str(e.id);
    o.u8(std::uint8_t(e.kind));
    o.vec(e.labels, [](BinaryWriter& o2, const std::string& l) { o2.str(l); });
    o.str(e.room);
    o.vec2(e.at);
    o.vec2(e.size);
    o.f64(e.height);
    o.f64(e.yaw);
    o.fvec3(e.albedo);
  });
  w.vec(s.lights, [](BinaryWriter& o, const PointLight& l) {
    o.str(l.id);
    o.vec3(l.position);
    o.fvec3(l.intensity);
    o.f32(l.constant);
    o.f32(l.linear);
    o.f32(l.quadratic);
    o.f64(l.radius);
  });
  w.vec(s.groups, [](BinaryWriter& o, const VisitorGroup& g) {
    o.str(g.id);
    o.i32(g.size);
    o.u64(g.tastes.size());
    for (const auto& [label, weight] : g.tastes) {  // std::map: sorted, deterministic
      o.str(label);
      o.f64(weight);
    }
    o.u8(std::uint8_t(g.strategy));
    o.f64(g.entry_time);
    o.str(g.entry_door);
    o.f64(g.time_budget);
    o.f64(g.speed);
  });
  w.vec(s.people, [](BinaryWriter& o, const PersonPlacement& p) {
    o.str(p.id);
    o.vec2(p.at);
    o.f64(p.heading);
    o.vec2(p.velocity);
    o.vec(p.route, [](BinaryWriter& q, const glm::dvec2& w) { q.vec2(w); });
    o.f64(p.speed);
    o.u8(std::uint8_t(p.repeat));
  });
}

void write_command(BinaryWriter& w, const PersonCommand& c) {
  w.u32(c.id);
  w.u8(std::uint8_t(c.kind));
  w.vec2(c.target);
  for (const std::optional<double>& a : {c.head_yaw, c.head_pitch, c.torso_yaw}) {
    w.boolean(a.has_value());
    if (a) w.f64(*a);
  }
}

PersonCommand read_command(BinaryReader& r) {
  PersonCommand c;
  const std::size_t at = r.offset();
  const std::uint32_t id = r.u32("command person id");
  if (id < 1 || id > 65535) r.fail("command person id " + std::to_string(id) + " is unknown", at);
  c.id = std::uint16_t(id);
  const std::uint8_t kind = r.u8("command kind");
  if (kind > 2) r.fail("command kind " + std::to_string(kind) + " is unknown", at);
  c.kind = PersonCommand::Kind(kind);
  c.target = r.vec2("command target");
  for (std::optional<double>* a : {&c.head_yaw, &c.head_pitch, &c.torso_yaw})
    if (r.boolean("command joint given")) *a = r.f64("command joint target");
  return c;
}

void write_driven(BinaryWriter& w, const DrivenPerson& d) {
  w.boolean(d.visitor);
  w.u8(std::uint8_t(d.kind));
  w.vec2(d.target);
  w.vec(d.path, [](BinaryWriter& q, const glm::dvec2& p) { q.vec2(p); });
  w.u64(d.next);
  w.f64(d.along);
  w.boolean(d.has_joints);
  w.f64(d.torso_yaw);
  w.f64(d.head_yaw);
  w.f64(d.head_pitch);
}

DrivenPerson read_driven(BinaryReader& r) {
  DrivenPerson d;
  const std::size_t at = r.offset();
  d.visitor = r.boolean("driven visitor");
  const std::uint8_t kind = r.u8("driven kind");
  if (kind > 1) r.fail("driven kind " + std::to_string(kind) + " is not goal or velocity", at);
  d.kind = PersonCommand::Kind(kind);
  d.target = r.vec2("driven target");
  d.path = r.vec<glm::dvec2>("driven path", 16, [](BinaryReader& q) { return q.vec2("waypoint"); });
  d.next = r.u64("driven next waypoint");
  if (d.kind == PersonCommand::Kind::Goal && (d.path.empty() || d.next >= d.path.size()))
    r.fail("driven path and waypoint do not fit", at);
  d.along = r.f64("driven distance walked");
  d.has_joints = r.boolean("driven joints given");
  d.torso_yaw = r.f64("driven torso yaw");
  d.head_yaw = r.f64("driven head yaw");
  d.head_pitch = r.f64("driven head pitch");
  return d;
}

void write_off_route(BinaryWriter& w, const PlacedOffRoute& o) {
  w.f64(o.delay);
  w.boolean(o.off);
  w.vec2(o.position);
  w.vec2(o.velocity);
  w.f64(o.heading);
  w.f64(o.left_at);
  w.vec(o.back, [](BinaryWriter& q, const glm::dvec2& p) { q.vec2(p); });
  w.f64(o.back_along);
}

PlacedOffRoute read_off_route(BinaryReader& r) {
  PlacedOffRoute o;
  o.delay = r.f64("route delay");
  o.off = r.boolean("off route");
  o.position = r.vec2("off-route position");
  o.velocity = r.vec2("off-route velocity");
  o.heading = r.f64("off-route heading");
  o.left_at = r.f64("route time left at");
  o.back = r.vec<glm::dvec2>("path back", 16, [](BinaryReader& q) { return q.vec2("waypoint"); });
  o.back_along = r.f64("distance walked back");
  return o;
}

std::string digest(std::string_view bytes) {
  return sha256_hex(std::span<const std::uint8_t>(
      reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
}

}  // namespace

std::string checkpoint_file_name(int frame) {
  SYNMOV_INVARIANT(frame >= 0, "checkpoint_frame_non_negative");
  char name[32];
  std::snprintf(name, sizeof name, "frame_%08d.ckpt", frame);
  return name;
}

std::optional<CheckpointFile> latest_checkpoint_at_or_before(const std::filesystem::path& dir,
                                                             int frame) {
  std::error_code ec;
  std::filesystem::directory_iterator it(dir, ec);
  if (ec) throw Error(dir.string() + ": cannot read the checkpoints folder: " + ec.message());
  std::optional<CheckpointFile> best;
  for (const std::filesystem::directory_entry& e : it) {
    // "frame_" + at least 8 digits + ".ckpt", the frame within int (checkpoint_file_name).
    const std::string name = e.path().filename().string();
    constexpr std::string_view kPrefix = "frame_", kSuffix = ".ckpt";
    if (name.size() < kPrefix.size() + 8 + kSuffix.size() || name.rfind(kPrefix, 0) != 0 ||
        name.compare(name.size() - kSuffix.size(), kSuffix.size(), kSuffix) != 0)
      continue;
    const std::string digits =
        name.substr(kPrefix.size(), name.size() - kPrefix.size() - kSuffix.size());
    if (digits.size() > 10 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const long long f = std::stoll(digits);
    if (f > frame) continue;
    // Ties (frame_00000050 and frame_000000050) go to the smaller name: the choice depends on
    // the folder's content, not on the file system's listing order.
    if (!best || f > best->frame || (f == best->frame && name < best->path.filename().string()))
      best = CheckpointFile{int(f), e.path()};
  }
  return best;
}

std::string World::checkpoint_key() const {
  BinaryWriter w;
  w.str("synmov world checkpoint key");
  put_scene(w, scene_);
  w.boolean(options_.people);
  w.boolean(visitor_groups_simulated());
  return digest(w.bytes());
}

int World::people_frame() const {
  return people_ ? people_->frame : -1;
}

std::string World::checkpoint() const {
  if (!options_.people)
    throw Error("world: no checkpoint of a World without people (WorldOptions::people = false)");
  if (!people_)
    throw Error("world: no checkpoint before the first people_at (there is no state yet)");
  BinaryWriter payload;
#ifdef SYNMOV_WORLD_HAVE_CROWD
  payload.boolean(people_->crowd != nullptr);
  if (people_->crowd) people_->crowd->save_state(payload);
#else
  payload.boolean(false);
#endif
  payload.vec(people_->animators,
              [](BinaryWriter& w, const Animator& a) { write_character_state(w, a.state()); });
  // Version 2 (issue 17): the character clients' commands, the driven people and the placed
  // people's departures from their routes.
  payload.vec(commands_, [](BinaryWriter& w, const std::pair<int, PersonCommand>& e) {
    w.i32(e.first);
    write_command(w, e.second);
  });
  payload.u64(people_->driven.size());
  for (const auto& [id, d] : people_->driven) {  // std::map: by id
    payload.u32(id);
    write_driven(payload, d);
  }
  payload.vec(people_->placed, write_off_route);
  BinaryWriter w;
  w.raw(std::string_view(kMagic, sizeof kMagic));
  w.u32(kCheckpointVersion);
  w.raw(checkpoint_key());
  w.i64(people_->frame);
  w.u64(payload.bytes().size());
  w.raw(payload.bytes());
  std::string out = w.take();
  out += digest(out);
  return out;
}

void World::save_checkpoint(const std::filesystem::path& file) const {
  write_file_atomic(file, checkpoint());
}

int World::restore_checkpoint(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error("checkpoint '" + file.string() + "': cannot be opened for reading");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error("checkpoint '" + file.string() + "': read failed");
  return restore_checkpoint(bytes, file.string());
}

int World::restore_checkpoint(std::string_view bytes, const std::string& name) {
  BinaryReader r(bytes, "checkpoint '" + name + "'");
  if (!options_.people)
    r.fail("this World has no people (WorldOptions::people = false) to restore", 0);
  if (bytes.size() < sizeof kMagic &&
      (bytes.empty() || std::memcmp(bytes.data(), kMagic, bytes.size()) == 0))
    r.fail("truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the magic", 0);
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    r.fail("not a synmov checkpoint (the file does not start with \"SYNMOVCK\")", 0);
  r.raw(sizeof kMagic, "magic");
  const std::uint32_t version = r.u32("format version");
  if (version != kCheckpointVersion)
    r.fail("format version " + std::to_string(version) + ", this synmov reads version " +
               std::to_string(kCheckpointVersion),
           sizeof kMagic);
  const std::size_t key_at = r.offset();
  const std::string key(r.raw(kHexLen, "scene key"));
  const std::size_t frame_at = r.offset();
  const std::int64_t frame = r.i64("frame");
  const std::size_t size_at = r.offset();
  const std::uint64_t size = r.u64("payload size");
  if (size > r.left() || r.left() - size < kHexLen)
    r.fail("truncated: the header announces " + std::to_string(size) + " bytes of state and a " +
               std::to_string(kHexLen) + "-byte checksum, " + std::to_string(r.left()) +
               " bytes follow",
           size_at);
  if (r.left() - size > kHexLen)
    r.fail(std::to_string(r.left() - size - kHexLen) + " bytes after the end of the checkpoint",
           std::size_t(r.offset() + size + kHexLen));
  const std::size_t body = std::size_t(r.offset() + size);
  if (digest(bytes.substr(0, body)) != bytes.substr(body))
    r.fail("damaged: the sha256 of its bytes is not the one it ends with", body);
  if (key != checkpoint_key())
    r.fail("made for another scene or other people options (scene key " + key +
               ", this World's is " + checkpoint_key() + ")",
           key_at);
  if (frame < 0 || frame > std::int64_t(kMaxSceneSeconds * 1000.0))
    r.fail("frame " + std::to_string(frame) + " is out of range", frame_at);
  // The state, read up to the checksum; offsets in messages count from the file's start.
  BinaryReader p(bytes.substr(0, body), r.what());
  p.raw(r.offset(), "header");
  std::unique_ptr<People> people = start_people();
  const std::size_t crowd_at = p.offset();
  const bool has_crowd = p.boolean("crowd present");
#ifdef SYNMOV_WORLD_HAVE_CROWD
  if (has_crowd != (people->crowd != nullptr))
    p.fail(has_crowd ? "holds a crowd for a scene without visitor groups"
                     : "holds no crowd for a scene with visitor groups",
           crowd_at);
  if (people->crowd) people->crowd->load_state(p);
#else
  if (has_crowd) p.fail("holds a crowd that this build cannot simulate", crowd_at);
#endif
  const std::size_t anim_at = p.offset();
  const std::size_t n = p.count("placed people", 1);
  if (n != people->animators.size())
    p.fail(std::to_string(n) + " placed people for a scene of " +
               std::to_string(people->animators.size()),
           anim_at);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t at = p.offset();
    const CharacterState state = read_character_state(p);
    try {
      people->animators[i].restore(state);
    } catch (const Error& e) {
      p.fail("placed person " + std::to_string(i) + ": " + e.what(), at);
    }
  }
  std::vector<std::pair<int, PersonCommand>> commands =
      p.vec<std::pair<int, PersonCommand>>("commands", 4 + 1 + 2 + 16 + 3, [&](BinaryReader& q) {
        const std::size_t at = q.offset();
        const int f = q.i32("command frame");
        if (f < 1) q.fail("command frame " + std::to_string(f) + " is not >= 1", at);
        return std::pair<int, PersonCommand>(f, read_command(q));
      });
  for (std::size_t k = 1; k < commands.size(); ++k)
    if (commands[k].first < commands[k - 1].first) p.fail("the commands are not by frame");
  const std::size_t placed_first = scene_.placed_person_id(0);
  const std::size_t total = placed_first - 1 + scene_.people.size();
  const std::size_t nd = p.count("driven people", 4 + 1 + 1 + 16 + 8 + 8 + 8 + 1 + 24);
  for (std::size_t k = 0; k < nd; ++k) {
    const std::size_t at = p.offset();
    const std::uint32_t id = p.u32("driven person id");
    if (id < 1 || id > total) p.fail("driven person " + std::to_string(id) + " is unknown", at);
    DrivenPerson d = read_driven(p);
    if (d.visitor != (id < placed_first))
      p.fail("driven person " + std::to_string(id) + " is of the wrong kind", at);
    if (!people->driven.emplace(std::uint16_t(id), std::move(d)).second)
      p.fail("driven person " + std::to_string(id) + " is listed twice", at);
  }
  const std::size_t off_at = p.offset();
  std::vector<PlacedOffRoute> placed =
      p.vec<PlacedOffRoute>("placed people's routes", 1 + 8 * 8, read_off_route);
  if (placed.size() != people->animators.size())
    p.fail(std::to_string(placed.size()) + " placed people's routes for a scene of " +
               std::to_string(people->animators.size()),
           off_at);
  people->placed = std::move(placed);
  if (!p.at_end()) p.fail(std::to_string(p.left()) + " bytes of state left unread");
  if (!commands.empty() || !people->driven.empty()) make_routers();
  people->frame = int(frame);
  people_ = std::move(people);
  commands_ = std::move(commands);
  return int(frame);
}

}  // namespace synmov
