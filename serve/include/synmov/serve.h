// serve/: a World as a server (issue 17; docs/serve.md). Camera clients subscribe to views and
// receive every frame the world produces; PTZ and character clients send commands; every
// command is logged with the frame it takes effect, so `synmov replay` reproduces a session's
// frames bit for bit offline. The protocol is serve/proto/synmov_serve/v1/serve.proto (gRPC);
// this header needs no gRPC.
//
// Time: frame f is at f / fps seconds. The world steps one frame at a time: frame f + 1 is made
// once every lockstep subscriber has acknowledged frame f (Server::run). A command takes effect
// at a frame after the last one produced, the one the client names or else the next one; the
// frame is the server's answer to the client and a line of the log.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "synmov/world.h"

namespace synmov::serve {

/// Channels a view can carry (SubscribeRequest.channels): a bit set.
using ChannelBits = unsigned;
inline constexpr ChannelBits kServeRgb = 1, kServeDepth = 2, kServeIds = 4, kServeLabels = 8,
                             kServeCalibration = 16;
/// "rgb,depth,ids,labels,calibration" order names of the bits set in `bits`.
std::vector<std::string> channel_names(ChannelBits bits);
/// The bits of channel names as channel_names writes them. Throws Error naming an unknown one.
ChannelBits channel_bits(const std::vector<std::string>& names);
/// The render channels (synmov/render/renderer.h ChannelMask) the bits need.
ChannelMask render_channels(ChannelBits bits);

/// The host part of "host:port" ("[::1]:port" for IPv6) is a loopback address: 127.0.0.0/8,
/// ::1 or "localhost".
bool is_loopback_address(const std::string& listen);

struct ServeOptions {
  /// host:port to listen on; port 0 picks a free one (Server::port). Only loopback addresses
  /// unless allow_remote (the protocol has no encryption; docs/serve.md).
  std::string listen = "127.0.0.1:50051";
  bool allow_remote = false;
  /// What CommandCamera and CommandPerson must carry in the metadata "synmov-token"; "" = no
  /// client may command (PERMISSION_DENIED), frames are still served.
  std::string token;
  std::filesystem::path log;  ///< session log (docs/serve.md); "" = none
  int first_frame = 0;        ///< the session's frames [first_frame, end_frame)
  int end_frame = 1;
  int width = 0, height = 0;  ///< served size (Camera::resized); 0 = each camera's own
  int threads = 1;            ///< render threads, >= 1; frames do not depend on it
  /// A lockstep subscriber that has not acknowledged a frame this many seconds after it was
  /// sent is dropped (its stream ends with DEADLINE_EXCEEDED) and the world goes on.
  double lockstep_timeout = 10.0;
  /// The first frame waits until this many subscribers have joined (>= 1); later frames wait
  /// for at least one subscriber: a world nobody watches does not run.
  int wait_clients = 1;
  double max_rate = 0.0;  ///< at most this many frames per second; 0 = as fast as rendered
  int max_clients = 64;   ///< subscribers at once; more are refused (RESOURCE_EXHAUSTED)
  /// Commands waiting for their frame at once, over all clients; more are refused
  /// (RESOURCE_EXHAUSTED): a flood cannot grow the server's memory.
  int max_pending_commands = 4096;
  /// A command may name a frame at most this far after the last one produced.
  int max_command_lead = 100000;
};

/// What the log's header names (docs/serve.md): enough for `synmov replay` to rebuild the world
/// and check that it is the same scene.
struct SessionIdentity {
  std::string scene_path;    ///< "" = the built-in museum
  std::string scene_sha256;  ///< of the scene file's bytes, or of the built-in museum's text
  std::uint64_t seed = 0;
  /// The render set-up as JSON text (an object; `synmov serve` writes backend, size, texel,
  /// cull, people): copied into the header's "options".
  std::string options_json = "{}";
};

/// What one view (a scene camera) cost the server so far (Server::stats). Counts, not times:
/// they depend on the subscribers and their channels, never on timing, except frames_skipped
/// and the free-running subscribers' share of frames_delivered.
struct ViewStats {
  std::string camera;                    ///< Camera::id
  std::uint64_t frames_rendered = 0;     ///< World::render calls (one per frame watched, or 0
                                         ///< when only calibration is asked)
  std::uint64_t buffers_serialized = 0;  ///< frame messages encoded: one per frame and
                                         ///< distinct channel set among its subscribers
  std::uint64_t frames_delivered = 0;    ///< (subscriber, frame) pairs handed to a stream
  /// Handed but never written: a free-running subscriber's waiting frame replaced by a newer one.
  std::uint64_t frames_skipped = 0;
};

/// The server's counters (Server::stats), per scene camera in Scene::cameras order.
struct ServerStats {
  std::vector<ViewStats> views;
  /// The most frame buffers any one subscriber's stream held at once over the session: the one
  /// being written plus the one waiting. <= 2 by construction (docs/serve.md, "bounded memory
  /// per client"); each is a shared reference to the view's one buffer, not a copy.
  int max_buffers_held = 0;
};

/// One running session. The World and Renderer are used by run()'s thread only, after start().
class Server {
 public:
  /// Checks the options (Error naming the option: a non-loopback address without allow_remote,
  /// an empty frame range, a camera of another size...). Nothing is bound yet.
  Server(World& world, Renderer& renderer, ServeOptions options, SessionIdentity identity);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Binds the address and starts serving requests; opens the log and writes its header.
  /// Throws Error when the address cannot be bound or the log cannot be written.
  void start();
  /// The port bound (after start).
  int port() const;
  /// Steps the world: produces every frame of the session as subscribers allow (see
  /// ServeOptions), then ends every stream (OK) and returns. Returns early after stop().
  /// Throws Error when a frame cannot be made (the streams end with INTERNAL first).
  void run();
  /// Ends run() at the next frame boundary; callable from any thread (a signal handler's
  /// thread excepted).
  void stop();
  /// Frames produced so far (for tests and the load run).
  int frames_produced() const;
  /// The counters so far; callable from any thread (consistent as of the last frame produced
  /// when called after run() returns).
  ServerStats stats() const;

  /// The server's state (server.cpp; public only so that its gRPC handlers can name it).
  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// The session log (docs/serve.md): JSON lines, appended and flushed as the session goes, so a
// crash leaves every line before it complete. Line 1 the header, then in order the commands
// (each before the frame it takes effect) and the frames with their views.

/// A camera command as logged.
struct LoggedCamera {
  std::uint64_t sequence = 0;
  CameraCommand command;  ///< command.frame = the frame it took effect
};
/// One produced frame: the views rendered, camera id -> channels.
struct LoggedFrame {
  int frame = 0;
  std::vector<std::pair<std::string, ChannelBits>> views;
};
/// A person command as logged (issue 17's character clients; World::command_person).
struct LoggedPerson {
  std::uint64_t sequence = 0;
  int frame = 0;
  std::uint16_t id = 0;
  int kind = 0;  ///< 0 goal, 1 velocity, 2 release (serve.proto PersonCommand.Kind)
  double x = 0.0, y = 0.0;
  std::optional<double> head_yaw, head_pitch, torso_yaw;
};
using LogEvent = std::variant<LoggedCamera, LoggedPerson, LoggedFrame>;

/// The world's half of a person command: World::command_person with the command's kind, target
/// and joint targets, the one conversion the server and `synmov replay` share. Throws Error as
/// command_person does (unknown id, goal off the plan or unreachable, absurd speed or angle).
/// Call it between people_at(p.frame - 1) and people_at(p.frame).
void apply_person_command(World& world, const LoggedPerson& p);

struct SessionLog {
  SessionIdentity identity;
  int first_frame = 0, end_frame = 0;
  std::vector<LogEvent> events;  ///< in the order they happened
};

/// Reads a log. A last line without its newline (the server was killed while writing it) is
/// ignored; any other malformed line throws Error naming the file, the line and the field.
SessionLog read_session_log(const std::filesystem::path& path);

}  // namespace synmov::serve
