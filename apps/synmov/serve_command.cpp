// `synmov serve`: the world as a gRPC server (serve/, docs/serve.md), and `synmov replay`: a
// session's frames again, offline, from its log.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_args.h"
#include "commands.h"
#include "frame_job.h"
#include "output.h"
#include "synmov/serve.h"

namespace synmov::apps {

namespace fs = std::filesystem;

namespace {

constexpr const char* kServeUsage = R"(usage: synmov serve [scene.json] [options]

Runs a scene (default: the built-in museum) as a server (docs/serve.md; protocol
serve/proto/synmov_serve/v1/serve.proto, gRPC). Camera clients subscribe to cameras and get every
frame (rgb, depth, ids, labels, calibration); lockstep clients make the world wait for their
acknowledgement of each frame; PTZ and character clients send commands (with the token). Prints
"synmov serve: listening on HOST:PORT" once it accepts clients; ends after the last frame.

options:
  --listen HOST:PORT     where to listen (default 127.0.0.1:50051; port 0: any free port). Only
                         loopback addresses (127.x.x.x, ::1, localhost) unless --allow-remote
  --allow-remote         allow any address (the protocol is not encrypted: a trusted network only)
  --token TEXT           what CommandCamera / CommandPerson must carry (metadata synmov-token);
                         without a token (or --token-file) no client may command
  --token-file FILE      the token from a file's first line
  --log FILE             the session log (every command with its frame; synmov replay reads it)
  --frames A:B           the session's frames A .. B-1 (default 0:90000)
  --size WxH             served size of every camera (intrinsics scaled)
  --no-people            the static scene only
  --wait-clients N       the first frame waits for N subscribers (default 1)
  --lockstep-timeout S   drop a lockstep subscriber that has not acknowledged a frame S seconds
                         after it was sent (default 10)
  --max-rate FPS         at most FPS frames per second (default 0: as fast as rendered)
  --max-clients N        subscribers at once (default 64)
  --threads N            render threads (default: hardware threads); frames do not depend on it
  --backend NAME         software (default) or gl
  --texel METRES         lightmap texel side (default 0.25; 0 = no bake)
  --bake-cache DIR       where baked lightmaps are kept
  --no-cull              draw every room and shadow volume (same pixels, slower)
)";

constexpr int kDefaultServeEnd = 90000;

struct ServeArgs {
  FrameJobArgs job;
  serve::ServeOptions serve;
  std::string token_file;
  bool people = true;
};

ServeArgs parse_serve_args(int argc, char** argv) {
  ServeArgs a;
  a.job.last = kDefaultServeEnd;
  ArgReader r(argc, argv);
  while (!r.done()) {
    bool opt = false;
    const std::string tok = r.next(opt);
    if (common_token(tok, opt, &a.job.scene_path)) continue;
    if (tok == "--cameras" || tok == "--roi")
      throw UsageError(tok + ": serve serves every camera of the scene, whole");
    if (parse_frame_job_option(tok, r, a.job)) continue;
    if (tok == "--listen") {
      a.serve.listen = r.value(tok);
      if (a.serve.listen.empty() || a.serve.listen.find(':') == std::string::npos)
        throw UsageError("--listen: expected HOST:PORT, got '" + a.serve.listen + "'");
    } else if (tok == "--allow-remote") {
      r.no_value(tok);
      a.serve.allow_remote = true;
    } else if (tok == "--token") {
      a.serve.token = r.value(tok);
      if (a.serve.token.empty()) throw UsageError("--token: empty token");
    } else if (tok == "--token-file") {
      a.token_file = r.value(tok);
      if (a.token_file.empty()) throw UsageError("--token-file: empty path");
    } else if (tok == "--log") {
      a.serve.log = r.value(tok);
      if (a.serve.log.empty()) throw UsageError("--log: empty path");
    } else if (tok == "--no-people") {
      r.no_value(tok);
      a.people = false;
    } else if (tok == "--wait-clients") {
      a.serve.wait_clients = int(parse_int(tok, r.value(tok), 1, 1024));
    } else if (tok == "--lockstep-timeout") {
      a.serve.lockstep_timeout = parse_double(tok, r.value(tok), 0.001, 86400.0);
    } else if (tok == "--max-rate") {
      a.serve.max_rate = parse_double(tok, r.value(tok), 0.0, 100000.0);
    } else if (tok == "--max-clients") {
      a.serve.max_clients = int(parse_int(tok, r.value(tok), 1, 4096));
    } else {
      throw UsageError("unknown option '" + tok + "'");
    }
  }
  if (!a.serve.token.empty() && !a.token_file.empty())
    throw UsageError("--token and --token-file: give one");
  if (!a.serve.allow_remote && !serve::is_loopback_address(a.serve.listen))
    throw UsageError("--listen " + a.serve.listen +
                     ": not a loopback address; the protocol is not encrypted: add "
                     "--allow-remote to listen there anyway");
  return a;
}

std::string scene_sha256(const std::string& path) {
  if (path.empty()) {
    const std::string_view t = builtin_museum_json();
    return sha256_hex(
        std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(t.data()), t.size()));
  }
  return sha256_file(path);
}

// The set-up a replay must repeat to get the same bytes (the log's "options").
nlohmann::json render_setup(const FrameJobArgs& job, bool people) {
  return {{"backend", job.backend}, {"width", job.width}, {"height", job.height},
          {"texel", job.texel},     {"cull", job.cull},   {"people", people}};
}

// Stops a server when a signal arrives (checked ten times a second).
class SignalWatch {
 public:
  explicit SignalWatch(serve::Server& s)
      : thread_([this, &s] {
          while (!done_) {
            if (interrupted()) {
              s.stop();
              return;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
          }
        }) {}
  ~SignalWatch() {
    done_ = true;
    thread_.join();
  }

 private:
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace

void parse_serve_options(int argc, char** argv) {
  (void)parse_serve_args(argc, argv);
}

int run_serve_command(int argc, char** argv) {
  ServeArgs args;
  if (const int rc = parse_command_line("serve", kServeUsage, parse_serve_args, argc, argv, args);
      rc >= 0)
    return rc;
  if (!args.token_file.empty()) {
    std::ifstream in(args.token_file);
    if (!in) throw Error("--token-file " + args.token_file + ": cannot read");
    std::getline(in, args.serve.token);
    if (args.serve.token.empty()) throw Error("--token-file " + args.token_file + ": empty token");
  }
  install_interrupt_handlers();
  FrameJob job = prepare_frame_job(args.job);
  WorldOptions wo = job.world;
  wo.people = args.people;
  World world(job.scene, wo);
  serve::SessionIdentity id;
  id.scene_path = args.job.scene_path;
  id.scene_sha256 = scene_sha256(args.job.scene_path);
  id.seed = job.scene.seed;
  id.options_json = render_setup(args.job, args.people).dump();
  args.serve.first_frame = args.job.first;
  args.serve.end_frame = args.job.last;
  args.serve.width = args.job.width;
  args.serve.height = args.job.height;
  args.serve.threads = job.threads;
  serve::Server server(world, *job.renderer, args.serve, id);
  server.start();
  std::printf("synmov serve: listening on %s\n",
              (args.serve.listen.substr(0, args.serve.listen.rfind(':')) + ":" +
               std::to_string(server.port()))
                  .c_str());
  std::fflush(stdout);
  {
    SignalWatch watch(server);
    server.run();
  }
  std::printf("synmov serve: %d frames served\n", server.frames_produced());
  if (interrupted()) return kExitInterruptedBase + interrupted();
  return 0;
}

// --- replay ---

namespace {

constexpr const char* kReplayUsage = R"(usage: synmov replay LOG --out DIR [options]

Makes a served session's frames again, offline, from its log (synmov serve --log): the same
scene (checked by its sha256), set-up and commands at the same frames give the same bytes.
Writes, per frame the session produced and camera it served, the channels it served:
  <out>/<camera>/rgb/NNNNNN.png         8-bit sRGB (as synmov render)
  <out>/<camera>/depth/NNNNNN.npy       float32 planar depth, metres (numpy.load); .exr beside
  <out>/<camera>/instance/NNNNNN.png    16-bit person ids ("ids" in the protocol)
  <out>/<camera>/labels/NNNNNN.png      8-bit CDnet labels
  <out>/<camera>/calibration.json       the camera at home; a PTZ camera also gets
  <out>/<camera>/calibration/NNNNNN.json  its calibration at every frame served
and <out>/manifest.sha256.

options:
  --out DIR          output folder (default ./replay)
  --scene FILE       the scene file, when it is no longer where the log says
  --threads N        render threads (output does not depend on it)
  --bake-cache DIR   where baked lightmaps are kept
  --quiet            no progress
)";

struct ReplayArgs {
  std::string log;
  std::string scene;
  fs::path out = "replay";
  int threads = 0;
  std::string bake_cache = "default";
  bool quiet = false;
};

ReplayArgs parse_replay_args(int argc, char** argv) {
  ReplayArgs a;
  ArgReader r(argc, argv);
  while (!r.done()) {
    bool opt = false;
    const std::string tok = r.next(opt);
    if (common_token(tok, opt, &a.log)) continue;
    if (tok == "--out") {
      a.out = r.value(tok);
      if (a.out.empty()) throw UsageError("--out: empty path");
    } else if (tok == "--scene") {
      a.scene = r.value(tok);
      if (a.scene.empty()) throw UsageError("--scene: empty path");
    } else if (tok == "--threads") {
      a.threads = int(parse_int(tok, r.value(tok), 1, 256));
    } else if (tok == "--bake-cache") {
      a.bake_cache = r.value(tok);
    } else if (tok == "--quiet") {
      r.no_value(tok);
      a.quiet = true;
    } else {
      throw UsageError("unknown option '" + tok + "'");
    }
  }
  if (a.log.empty()) throw UsageError("give the session log (synmov serve --log FILE)");
  return a;
}

std::string frame_file(int f, const char* ext) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06d.%s", f, ext);
  return buf;
}

}  // namespace

void parse_replay_options(int argc, char** argv) {
  (void)parse_replay_args(argc, argv);
}

int run_replay_command(int argc, char** argv) {
  ReplayArgs args;
  if (const int rc =
          parse_command_line("replay", kReplayUsage, parse_replay_args, argc, argv, args);
      rc >= 0)
    return rc;
  install_interrupt_handlers();
  const serve::SessionLog log = serve::read_session_log(args.log);
  const std::string scene_path = args.scene.empty() ? log.identity.scene_path : args.scene;
  const std::string sha = scene_sha256(scene_path);
  if (sha != log.identity.scene_sha256)
    throw Error("scene " + (scene_path.empty() ? std::string("(built-in museum)") : scene_path) +
                " has sha256 " + sha + "; the session in " + args.log + " ran a scene with " +
                log.identity.scene_sha256);
  const nlohmann::json o = nlohmann::json::parse(log.identity.options_json);
  FrameJobArgs job;
  job.scene_path = scene_path;
  job.first = log.first_frame;
  job.last = log.end_frame;
  bool people = true;
  try {
    job.backend = o.at("backend").get<std::string>();
    job.width = o.at("width").get<int>();
    job.height = o.at("height").get<int>();
    job.texel = o.at("texel").get<double>();
    job.cull = o.at("cull").get<bool>();
    people = o.at("people").get<bool>();
  } catch (const nlohmann::json::exception& e) {
    throw Error("session log " + args.log + ": header field 'options': " + e.what());
  }
  job.threads = args.threads;
  job.bake_cache = args.bake_cache;
  FrameJob fj = prepare_frame_job(job);
  WorldOptions wo = fj.world;
  wo.people = people;
  World world(fj.scene, wo);
  if (log.identity.seed != fj.scene.seed)
    throw Error("session log " + args.log + ": seed " + std::to_string(log.identity.seed) +
                " is not the scene's " + std::to_string(fj.scene.seed));
  world.people_at(log.first_frame);
  OutputFolder out(args.out);
  std::vector<Camera> homes;
  for (const Camera& c : fj.scene.cameras)
    homes.push_back(job.width > 0 ? c.resized(job.width, job.height) : c);
  write_camera_calibrations(out, homes);
  int images = 0;
  for (const serve::LogEvent& ev : log.events) {
    if (interrupted()) {
      out.write_manifest();
      std::fprintf(stderr, "synmov replay: interrupted after %d images; every file is complete\n",
                   images);
      return kExitInterruptedBase + interrupted();
    }
    if (const auto* c = std::get_if<serve::LoggedCamera>(&ev)) {
      try {
        world.command_camera(c->command);
      } catch (const Error&) {
        // The session's world refused it the same way (its log says so in a "refused" line).
      }
      continue;
    }
    if (const auto* p = std::get_if<serve::LoggedPerson>(&ev)) {
      try {
        serve::apply_person_command(world, *p);
      } catch (const Error&) {
        // Refused in the session the same way (its log says so in a "refused" line).
      }
      continue;
    }
    const auto& lf = std::get<serve::LoggedFrame>(ev);
    const FrameContent content = world.people_at(lf.frame);
    for (const auto& view : lf.views) {
      // Not a structured binding: clang 14 cannot capture one in the lambda below.
      const std::string& id = view.first;
      const serve::ChannelBits bits = view.second;
      if (!fj.scene.find_camera(id))
        throw Error("session log " + args.log + ": frame " + std::to_string(lf.frame) +
                    " served camera '" + id + "', which the scene does not have");
      Camera cam = world.camera_at(id, lf.frame);
      if (job.width > 0) cam = cam.resized(job.width, job.height);
      const auto file = [&](const char* dir, const char* ext) {
        return out.file(fs::path(id) / dir / frame_file(lf.frame, ext));
      };
      if (bits & serve::kServeCalibration && cam.ptz) {
        out.folder(fs::path(id) / "calibration");
        write_file_atomic(file("calibration", "json"), calibration_json(cam));
      }
      const ChannelMask channels = serve::render_channels(bits);
      if (channels == 0) continue;
      RenderOptions ro;
      ro.channels = channels;
      ro.threads = fj.threads;
      const FrameBuffers fb = world.render(*fj.renderer, content, cam, ro);
      if (bits & serve::kServeRgb) {
        out.folder(fs::path(id) / "rgb");
        write_png(file("rgb", "png"), fb.rgb);
      }
      if (bits & serve::kServeDepth) {
        out.folder(fs::path(id) / "depth");
        write_npy(file("depth", "npy"), fb.depth);
        write_exr(file("depth", "exr"), fb.depth,
                  {{"synmov:depth",
                    "planar: metres along the optical axis (camera z) to the "
                    "surface seen; +inf where nothing"}});
      }
      if (bits & serve::kServeIds) {
        out.folder(fs::path(id) / "instance");
        write_png16(file("instance", "png"), fb.instance);
      }
      if (bits & serve::kServeLabels) {
        out.folder(fs::path(id) / "labels");
        write_png(file("labels", "png"), fb.labels);
      }
      ++images;
    }
  }
  out.write_manifest();
  if (!args.quiet)
    std::printf("synmov replay: %d images of %s -> %s\n", images, args.log.c_str(),
                args.out.string().c_str());
  return 0;
}

}  // namespace synmov::apps
