// `synmov strip`: a contact sheet of one person going through every animation class, a
// frame-by-frame transition, and a look-at, rendered with the software renderer, so people can
// look at the characters module's output.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_args.h"
#include "commands.h"
#include "synmov/characters.h"
#include "synmov/lib.h"
#include "synmov/raster.h"

namespace synmov::apps {
namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: synmov strip [--out strip.png] [--seed N] [--person ID] [--tile WxH] [--md3 DIR]\n"
    "\n"
    "Writes one PNG of 4 rows x 8 tiles of a person (drawn from the seed and person id, or the\n"
    "MD3 character in DIR: lower.md3, upper.md3, head.md3, animation.cfg) walking a fixed\n"
    "script at 25 fps: rows 1-3 sample idle, walk, run, stride left, stride right, walk\n"
    "backwards and an idle look-at every 0.42 s; row 4 shows the walk-to-run transition frame\n"
    "by frame. The camera follows the person from the front left.\n";

struct StripArgs {
  fs::path out = "strip.png";
  std::uint64_t seed = 1;
  int person = 1;
  int tile_w = 200, tile_h = 300;
  fs::path md3;
};

StripArgs parse_args(int argc, char** argv) {
  StripArgs a;
  ArgReader r(argc, argv);
  while (!r.done()) {
    bool option = false;
    const std::string tok = r.next(option);
    if (common_token(tok, option, nullptr)) {
      continue;
    } else if (tok == "--out") {
      a.out = r.value(tok);
    } else if (tok == "--seed") {
      a.seed = std::uint64_t(parse_int(tok, r.value(tok), 0, 2147483647L));
    } else if (tok == "--person") {
      a.person = int(parse_int(tok, r.value(tok), 1, 65535));
    } else if (tok == "--tile") {
      const std::string v = r.value(tok);
      const auto x = v.find('x');
      if (x == std::string::npos) throw UsageError("--tile: expected WxH, got '" + v + "'");
      a.tile_w = int(parse_int(tok, v.substr(0, x), 16, 2048));
      a.tile_h = int(parse_int(tok, v.substr(x + 1), 16, 2048));
    } else if (tok == "--md3") {
      a.md3 = r.value(tok);
    } else {
      throw UsageError("unknown option '" + tok + "'");
    }
  }
  return a;
}

/// A camera at `eye` looking at `target`, OpenCV convention (x right, y down, z forward).
Camera look_camera(const glm::dvec3& eye, const glm::dvec3& target, int w, int h) {
  Camera c;
  c.id = "strip";
  c.width = w;
  c.height = h;
  c.fx = c.fy = 1.6 * h;  // narrow field of view: a person fills the tile
  c.cx = (w - 1) / 2.0;
  c.cy = (h - 1) / 2.0;
  const glm::dvec3 fwd = glm::normalize(target - eye);
  const glm::dvec3 right = glm::normalize(glm::cross(fwd, glm::dvec3(0, 0, 1)));
  const glm::dvec3 down = glm::cross(fwd, right);
  c.R = glm::transpose(glm::dmat3(right, down, fwd));
  c.t = -(c.R * eye);
  c.near = 0.1;
  return c;
}

/// A checkered floor around the origin (so motion and foot contact are visible).
StaticGeometry floor_geometry(const glm::dvec2& centre) {
  StaticGeometry g;
  g.materials = {Material{glm::vec3(0.55f)}, Material{glm::vec3(0.35f)}};
  constexpr int kCells = 16;
  constexpr double kCell = 0.5;  // metres
  Mesh light, dark;
  light.name = "floor/light";
  dark.name = "floor/dark";
  light.material = 0;
  dark.material = 1;
  light.object_id = dark.object_id = 1;
  const double x0 = std::floor(centre.x / kCell) * kCell - kCells / 2 * kCell;
  const double y0 = std::floor(centre.y / kCell) * kCell - kCells / 2 * kCell;
  for (int i = 0; i < kCells; ++i)
    for (int j = 0; j < kCells; ++j) {
      const double x = x0 + i * kCell, y = y0 + j * kCell;
      const long parity = std::lround(x / kCell) + std::lround(y / kCell);
      Mesh& m = (parity % 2 == 0) ? light : dark;
      const std::uint32_t b = std::uint32_t(m.positions.size());
      for (auto [dx, dy] : {std::pair{0.0, 0.0}, {kCell, 0.0}, {kCell, kCell}, {0.0, kCell}}) {
        m.positions.push_back(glm::vec3(float(x + dx), float(y + dy), 0.0f));
        m.normals.push_back(glm::vec3(0, 0, 1));
      }
      m.indices.insert(m.indices.end(), {b, b + 1, b + 2, b, b + 2, b + 3});
    }
  g.meshes = {light, dark};
  g.object_names[1] = "floor";
  return g;
}

/// The script: world velocity (person heading 0 = +x) and optional look target at time t.
struct ScriptPoint {
  glm::dvec2 velocity;
  const char* label;
};
ScriptPoint script_at(double t) {
  if (t < 1.0) return {{0, 0}, "idle"};
  if (t < 3.0) return {{1.3, 0}, "walk"};
  if (t < 4.5) return {{3.5, 0}, "run"};
  if (t < 6.0) return {{0, 1.0}, "stride left"};
  if (t < 7.5) return {{0, -1.0}, "stride right"};
  if (t < 9.0) return {{-0.9, 0}, "walk back"};
  return {{0, 0}, "idle, look behind left"};
}

}  // namespace

void parse_strip_options(int argc, char** argv) {
  (void)parse_args(argc, argv);
}

int run_strip_command(int argc, char** argv) {
  StripArgs args;
  if (const int rc = parse_command_line("strip", kUsage, parse_args, argc, argv, args); rc >= 0)
    return rc;

  Md3ImportReport report;
  const CharacterModel model =
      args.md3.empty()
          ? build_procedural_person(draw_person_params(args.seed, std::uint64_t(args.person)))
          : load_md3_character(args.md3, {}, &report);
  for (const std::string& line : report.lines) std::fprintf(stderr, "md3: %s\n", line.c_str());

  constexpr double kDt = 1.0 / 25.0;
  constexpr int kCols = 8, kRows = 4;
  constexpr int kTotalFrames = 250;  // 10 s
  // Frames shown: rows 1-3 every 250/24 frames; row 4: the 8 frames after walk turns to run.
  std::vector<int> shown;
  for (int k = 0; k < kCols * 3; ++k)
    shown.push_back(int(std::lround(k * double(kTotalFrames) / 24)));
  const int run_start = 75;  // t = 3.0 s
  for (int k = 0; k < kCols; ++k) shown.push_back(run_start + k);

  Scene scene;
  scene.name = "strip";
  scene.source = "<synmov strip>";
  scene.ambient = glm::vec3(0.25f);
  PointLight key;
  key.id = "key";
  key.intensity = glm::vec3(14.0f);
  key.quadratic = 1.0f;
  PointLight fill = key;
  fill.id = "fill";
  fill.intensity = glm::vec3(5.0f);

  std::unique_ptr<Renderer> renderer = make_software_renderer();
  Image<std::uint8_t> sheet(kCols * args.tile_w, kRows * args.tile_h, 3, 255);
  Animator animator(model);
  CharacterInput in;
  animator.reset(in);
  int transitions_seen = 0;
  for (int frame = 0; frame <= kTotalFrames; ++frame) {
    const double t = frame * kDt;
    if (frame > 0) {
      const ScriptPoint sp = script_at(t);
      in.velocity = sp.velocity;
      in.position += glm::dvec3(in.velocity, 0.0) * kDt;
      in.joints.reset();
      if (t >= 9.0) {
        const glm::dvec3 target = in.position + glm::dvec3(-3.0, 2.0, 1.2);
        in.joints = look_at(in.position, in.heading, target, 0.93 * model.height,
                            animator.config().torso_limits, animator.config().head_limits,
                            &animator.state().joints);
      }
      const AnimClass before = animator.state().anim;
      animator.step(in, kDt);
      if (animator.state().anim != before) ++transitions_seen;
    }
    for (std::size_t slot = 0; slot < shown.size(); ++slot) {
      if (shown[slot] != frame) continue;
      const glm::dvec3 p = in.position;
      scene.lights = {key, fill};
      scene.lights[0].position = p + glm::dvec3(1.5, -2.0, 3.0);
      scene.lights[1].position = p + glm::dvec3(-2.0, 1.0, 2.5);
      const StaticGeometry statics = floor_geometry(glm::dvec2(p));
      std::vector<Mesh> dynamic;
      std::vector<Material> materials;
      append_pose(pose_person(model, animator.state(), std::uint16_t(args.person)), dynamic,
                  materials);
      const Camera cam = look_camera(p + glm::dvec3(3.2, -3.6, 1.7), p + glm::dvec3(0, 0, 0.9),
                                     args.tile_w, args.tile_h);
      const DrawList list = make_draw_list(scene, statics, dynamic, materials, cam);
      const FrameBuffers fb = renderer->render(list, RenderOptions{kChannelRgb, 1});
      const int ox = int(slot % kCols) * args.tile_w, oy = int(slot / kCols) * args.tile_h;
      for (int y = 0; y < args.tile_h; ++y)
        for (int x = 0; x < args.tile_w; ++x)
          for (int c = 0; c < 3; ++c) sheet.at(ox + x, oy + y, c) = fb.rgb.at(x, y, c);
      // A class colour bar along the top of the tile.
      const auto colour = id_colour(1u + std::uint32_t(animator.state().anim));
      for (int y = 0; y < 6; ++y)
        for (int x = 0; x < args.tile_w; ++x)
          for (int c = 0; c < 3; ++c)
            sheet.at(ox + x, oy + y, c) =
                animator.state().in_transition && x % 8 < 4 ? 255 : colour[c];
      std::fprintf(stderr, "tile %2zu: frame %3d t %5.2f s  class %-12s%s\n", slot, frame, t,
                   std::string(anim_class_name(animator.state().anim)).c_str(),
                   animator.state().in_transition ? "  (transition)" : "");
    }
  }
  write_png(args.out, sheet);
  std::printf("wrote %s (%dx%d, %d class changes)\n", args.out.string().c_str(), sheet.width,
              sheet.height, transitions_seen);
  return 0;
}

}  // namespace synmov::apps
