// The server (serve.h, docs/serve.md) on gRPC's callback API: requests are answered on gRPC's
// threads, the World is stepped and rendered on the thread that calls run() only.
//
// Frames: each frame of a view is rendered once with the channels its subscribers want together,
// and serialized once per distinct channel set into one immutable buffer that every subscriber's
// stream shares (grpc::Slice over a shared string: no copy per subscriber).
// Memory per subscriber is bounded: at most the frame being written and the newest one waiting
// (a free-running client that reads slowly skips frames; a lockstep one cannot fall behind, the
// world waits for its acknowledgement).
// Determinism: frames depend on the scene, the options and the commands with the frames they
// take effect, never on when clients call: the server assigns each command's frame (after the
// last frame whose commands were taken) and logs it before the frame is made.
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "frame_codec.h"
#include "session_log.h"
#include "synmov/serve.h"
#include "synmov_serve/v1/serve.grpc.pb.h"

namespace synmov::serve {

namespace pb = synmov::serve::v1;
using Clock = std::chrono::steady_clock;

namespace {

// Requests are small (the largest is a command): anything bigger is refused by gRPC with
// RESOURCE_EXHAUSTED before it is parsed.
constexpr int kMaxRequestBytes = 64 * 1024;
// How long the server waits, at the end of a session or on stop, for streams to end cleanly
// before it cancels them.
constexpr auto kShutdownGrace = std::chrono::seconds(2);
// The stepping thread wakes at least this often to look at lockstep deadlines and stop().
constexpr auto kPollInterval = std::chrono::milliseconds(50);

grpc::ByteBuffer shared_buffer(std::shared_ptr<const std::string> bytes) {
  auto* holder = new std::shared_ptr<const std::string>(std::move(bytes));
  grpc::Slice slice(
      const_cast<char*>((*holder)->data()), (*holder)->size(),
      [](void* p) { delete static_cast<std::shared_ptr<const std::string>*>(p); }, holder);
  return grpc::ByteBuffer(&slice, 1);
}

bool parse_buffer(const grpc::ByteBuffer& bb, google::protobuf::Message& m) {
  std::vector<grpc::Slice> slices;
  if (!bb.Dump(&slices).ok()) return false;
  std::string s;
  for (const grpc::Slice& sl : slices)
    s.append(reinterpret_cast<const char*>(sl.begin()), sl.size());
  return m.ParseFromString(s);
}

// A stream that ends at once with an error (a refused Subscribe).
class RefusedStream : public grpc::ServerWriteReactor<grpc::ByteBuffer> {
 public:
  explicit RefusedStream(const grpc::Status& s) { Finish(s); }
  void OnDone() override { delete this; }
};

std::string fmt(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

}  // namespace

class SubscribeStream;

// One subscriber. The fields under "server" are guarded by Server::Impl::m, the others by mu.
struct Subscriber {
  std::uint64_t id = 0;
  std::size_t camera = 0;  ///< index into Scene::cameras
  ChannelBits bits = 0;
  bool lockstep = true;
  // server
  int sent_frame = -1;   ///< last frame handed to the stream
  int acked_frame = -1;  ///< last frame acknowledged (lockstep)
  Clock::time_point sent_at;
  // mu
  std::mutex mu;
  SubscribeStream* stream = nullptr;  ///< null once the stream is done
  grpc::CallbackServerContext* context = nullptr;
  bool in_flight = false;                  ///< a write is outstanding (of `current`)
  grpc::ByteBuffer current;                ///< the message being written
  std::optional<grpc::ByteBuffer> newest;  ///< the next one (free-running: replaced by newer)
  bool finish_requested = false, finished = false, cancelled = false;
  grpc::Status finish_status;
};

struct Server::Impl {
  World& world;
  Renderer& renderer;
  ServeOptions opt;
  SessionIdentity identity;
  std::vector<Camera> served;  ///< every scene camera at the served size, home pose

  // Declared before the server, so destroyed after it.
  std::unique_ptr<grpc::Service> cameras_service, characters_service;
  std::unique_ptr<grpc::Server> grpc_server;
  int port = 0;
  SessionLogWriter log;

  mutable std::mutex m;
  std::condition_variable cv;
  std::map<std::uint64_t, std::shared_ptr<Subscriber>> subs;
  std::uint64_t next_subscription = 1;
  int produced;   ///< last frame produced (first_frame - 1 before any)
  int committed;  ///< last frame whose commands were taken: new ones take effect after it
  using Pending = std::variant<LoggedCamera, LoggedPerson>;
  std::map<int, std::vector<Pending>> pending;  ///< by frame, in sequence order
  int pending_count = 0;
  std::uint64_t next_sequence = 0;
  bool stopping = false, over = false;
  /// Counters (Server::stats): per scene camera, guarded by m; the peak and the skips are
  /// updated under a subscriber's mu, hence their own lock.
  std::vector<ViewStats> view_stats;
  mutable std::mutex stats_mu;
  int max_buffers_held = 0;
  std::vector<std::uint64_t> skipped;  ///< per scene camera, under stats_mu
  /// Stepping thread: each PTZ camera's pose at the last frame produced (home before any).
  std::map<std::size_t, PtzState> last_pose;

  Impl(World& w, Renderer& r, ServeOptions o, SessionIdentity id)
      : world(w),
        renderer(r),
        opt(std::move(o)),
        identity(std::move(id)),
        produced(opt.first_frame - 1),
        committed(opt.first_frame) {}

  // --- streams (any thread) ---
  void deliver(Subscriber& s, grpc::ByteBuffer buf);
  static void request_finish(Subscriber& s, const grpc::Status& status, bool cancel_write);
  void gone(std::uint64_t id) {
    std::lock_guard lk(m);
    subs.erase(id);
    cv.notify_all();
  }

  // --- requests (gRPC threads) ---
  grpc::Status check_token(const grpc::CallbackServerContext* ctx) const;
  grpc::ServerWriteReactor<grpc::ByteBuffer>* subscribe(grpc::CallbackServerContext* ctx,
                                                        const grpc::ByteBuffer* request);
  grpc::Status info(pb::Info* out) const;
  grpc::Status ack(const pb::AckRequest& req);
  grpc::Status command_camera(const grpc::CallbackServerContext* ctx, const pb::CameraCommand& c,
                              pb::CommandReply* reply);
  grpc::Status command_person(const grpc::CallbackServerContext* ctx, const pb::PersonCommand& c,
                              pb::CommandReply* reply);
  /// The frame a command takes effect (under m): `at` if given and allowed.
  grpc::Status assign_frame(const std::optional<std::int64_t>& at, int& frame) const;

  // --- stepping (run's thread) ---
  bool ready(int f, Clock::time_point last_frame_at) const;
  /// Removes the lockstep subscribers past their deadline (under m) and returns them, for
  /// their streams to be ended outside the lock.
  std::vector<std::shared_ptr<Subscriber>> drop_late(Clock::time_point now);
  void produce(int f, std::vector<Pending> commands,
               const std::map<std::size_t, std::set<ChannelBits>>& views,
               const std::vector<std::shared_ptr<Subscriber>>& receivers);
  void end_streams(const grpc::Status& status);
};

// The server-streaming half of Subscribe: writes what deliver() hands it, one at a time.
class SubscribeStream : public grpc::ServerWriteReactor<grpc::ByteBuffer> {
 public:
  SubscribeStream(Server::Impl* server, std::shared_ptr<Subscriber> sub)
      : server_(server), sub_(std::move(sub)) {}
  void OnWriteDone(bool ok) override {
    Subscriber& s = *sub_;
    bool write = false;
    std::optional<grpc::Status> finish;
    {
      std::lock_guard lk(s.mu);
      s.in_flight = false;
      if (!ok) s.cancelled = true;  // the client went away
      if (!s.cancelled && s.newest) {
        s.current = std::move(*s.newest);
        s.newest.reset();
        s.in_flight = write = true;
      } else if ((s.finish_requested || s.cancelled) && !s.finished) {
        s.finished = true;
        finish = s.finish_requested ? s.finish_status
                                    : grpc::Status(grpc::StatusCode::CANCELLED, "stream cancelled");
      }
    }
    if (write) StartWrite(&s.current);
    if (finish) Finish(*finish);
    if (!ok) server_->gone(s.id);
  }
  void OnCancel() override {
    Subscriber& s = *sub_;
    bool finish = false;
    {
      std::lock_guard lk(s.mu);
      s.cancelled = true;
      if (!s.in_flight && !s.finished) s.finished = finish = true;
    }
    if (finish) Finish(grpc::Status(grpc::StatusCode::CANCELLED, "stream cancelled"));
    server_->gone(s.id);
  }
  void OnDone() override {
    {
      std::lock_guard lk(sub_->mu);
      sub_->stream = nullptr;
      sub_->context = nullptr;
    }
    server_->gone(sub_->id);
    delete this;
  }
  void start_write(grpc::ByteBuffer* b) { StartWrite(b); }
  void finish(const grpc::Status& s) { Finish(s); }

 private:
  Server::Impl* server_;
  std::shared_ptr<Subscriber> sub_;
};

void Server::Impl::deliver(Subscriber& s, grpc::ByteBuffer buf) {
  SubscribeStream* stream = nullptr;
  {
    std::lock_guard lk(s.mu);
    if (!s.stream || s.finish_requested || s.cancelled) return;
    if (s.in_flight) {
      const bool replaced = s.newest.has_value();
      s.newest = std::move(buf);  // newest only: bounded memory per subscriber
      std::lock_guard st(stats_mu);
      if (replaced) ++skipped[s.camera];
      max_buffers_held = std::max(max_buffers_held, 2);
      return;
    }
    s.in_flight = true;
    s.current = std::move(buf);
    stream = s.stream;
    std::lock_guard st(stats_mu);
    max_buffers_held = std::max(max_buffers_held, 1);
  }
  // Outside the lock: a write's completion may run on this thread.
  stream->start_write(&s.current);
}

void Server::Impl::request_finish(Subscriber& s, const grpc::Status& status, bool cancel_write) {
  SubscribeStream* stream = nullptr;
  grpc::CallbackServerContext* ctx = nullptr;
  {
    std::lock_guard lk(s.mu);
    if (s.finished || s.finish_requested || !s.stream) return;
    s.finish_requested = true;
    s.finish_status = status;
    if (!s.in_flight) {
      s.finished = true;
      stream = s.stream;
    } else if (cancel_write) {
      ctx = s.context;  // a client that does not read: its write would never complete
    }
  }
  if (stream) stream->finish(status);
  if (ctx) ctx->TryCancel();
}

grpc::Status Server::Impl::check_token(const grpc::CallbackServerContext* ctx) const {
  if (opt.token.empty())
    return grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                        "this server was started without --token: camera and character control "
                        "are off");
  const auto& md = ctx->client_metadata();
  const auto it = md.find("synmov-token");
  if (it == md.end())
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                        "missing metadata 'synmov-token' (the server's --token)");
  const std::string given(it->second.data(), it->second.size());
  // Compared in time independent of where they differ.
  unsigned diff = given.size() == opt.token.size() ? 0u : 1u;
  for (std::size_t i = 0; i < given.size(); ++i)
    diff |= unsigned(std::uint8_t(given[i]) ^ std::uint8_t(opt.token[i % opt.token.size()]));
  if (diff != 0) return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "wrong synmov-token");
  return grpc::Status::OK;
}

grpc::ServerWriteReactor<grpc::ByteBuffer>* Server::Impl::subscribe(
    grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* request) {
  pb::SubscribeRequest req;
  if (!parse_buffer(*request, req))
    return new RefusedStream(
        grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "SubscribeRequest: malformed message"));
  const Scene& scene = world.scene();
  std::size_t camera = scene.cameras.size();
  for (std::size_t i = 0; i < scene.cameras.size(); ++i)
    if (scene.cameras[i].id == req.camera()) camera = i;
  if (camera == scene.cameras.size()) {
    std::string known;
    for (const Camera& c : scene.cameras) known += (known.empty() ? "" : ", ") + c.id;
    return new RefusedStream(
        grpc::Status(grpc::StatusCode::NOT_FOUND, "SubscribeRequest.camera: no camera '" +
                                                      req.camera().substr(0, 100) +
                                                      "' in this scene (cameras: " + known + ")"));
  }
  ChannelBits bits = 0;
  for (int c : req.channels()) {
    if (c < pb::RGB || c > pb::CALIBRATION)
      return new RefusedStream(
          grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                       "SubscribeRequest.channels: unknown channel " + std::to_string(c) +
                           " (RGB=1, DEPTH=2, IDS=3, LABELS=4, CALIBRATION=5)"));
    bits |= 1u << (c - 1);
  }
  if (bits == 0)
    return new RefusedStream(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                          "SubscribeRequest.channels: give at least one channel"));
  if (req.mode() != pb::MODE_UNSPECIFIED && req.mode() != pb::LOCKSTEP &&
      req.mode() != pb::FREE_RUN)
    return new RefusedStream(
        grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                     "SubscribeRequest.mode: unknown mode " + std::to_string(req.mode())));
  auto sub = std::make_shared<Subscriber>();
  sub->camera = camera;
  sub->bits = bits;
  sub->lockstep = req.mode() != pb::FREE_RUN;
  auto* stream = new SubscribeStream(this, sub);
  sub->stream = stream;
  sub->context = ctx;
  pb::ViewMessage hello;
  {
    std::lock_guard lk(m);
    if (over || stopping) {
      sub->stream = nullptr;
      delete stream;
      return new RefusedStream(
          grpc::Status(grpc::StatusCode::OUT_OF_RANGE, "the session is over: no more frames"));
    }
    if (int(subs.size()) >= opt.max_clients) {
      sub->stream = nullptr;
      delete stream;
      return new RefusedStream(grpc::Status(
          grpc::StatusCode::RESOURCE_EXHAUSTED,
          "this server takes at most " + std::to_string(opt.max_clients) + " subscribers"));
    }
    sub->id = next_subscription++;
    // It joins at the next frame: the one being waited for does not wait for it.
    sub->sent_frame = sub->acked_frame = produced;
    subs.emplace(sub->id, sub);
    pb::Subscribed* s = hello.mutable_subscribed();
    s->set_subscription(sub->id);
    s->set_camera(served[camera].id);
    s->set_width(served[camera].width);
    s->set_height(served[camera].height);
    s->set_next_frame(produced + 1);
    // Subscribed is written first: it occupies the stream before the stepping thread can see
    // the subscriber, so a frame made meanwhile waits in `newest` behind it.
    std::lock_guard sl(sub->mu);
    sub->current = shared_buffer(std::make_shared<const std::string>(hello.SerializeAsString()));
    sub->in_flight = true;
    cv.notify_all();
  }
  stream->start_write(&sub->current);
  return stream;
}

grpc::Status Server::Impl::info(pb::Info* out) const {
  const Scene& scene = world.scene();
  out->set_scene_name(scene.name);
  out->set_scene_sha256(identity.scene_sha256);
  out->set_seed(scene.seed);
  out->set_fps(scene.fps);
  out->set_protocol_version(1);
  for (const Camera& c : served) {
    pb::CameraInfo* ci = out->add_cameras();
    ci->set_id(c.id);
    ci->set_width(c.width);
    ci->set_height(c.height);
    if (c.ptz) {
      pb::PtzLimits* l = ci->mutable_ptz();
      l->set_pan_min(c.ptz->pan[0]);
      l->set_pan_max(c.ptz->pan[1]);
      l->set_tilt_min(c.ptz->tilt[0]);
      l->set_tilt_max(c.ptz->tilt[1]);
      l->set_zoom_min(c.ptz->zoom[0]);
      l->set_zoom_max(c.ptz->zoom[1]);
      l->set_pan_speed(c.ptz->pan_speed);
      l->set_tilt_speed(c.ptz->tilt_speed);
      l->set_zoom_speed(c.ptz->zoom_speed);
    }
  }
  out->set_first_frame(opt.first_frame);
  out->set_end_frame(opt.end_frame);
  std::lock_guard lk(m);
  out->set_frame(produced);
  return grpc::Status::OK;
}

grpc::Status Server::Impl::ack(const pb::AckRequest& req) {
  std::lock_guard lk(m);
  const auto it = subs.find(req.subscription());
  if (it == subs.end())
    return grpc::Status(grpc::StatusCode::NOT_FOUND, "AckRequest.subscription: no subscription " +
                                                         std::to_string(req.subscription()) +
                                                         " (ended, dropped or never made)");
  Subscriber& s = *it->second;
  if (!s.lockstep)
    return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                        "AckRequest: subscription " + std::to_string(s.id) +
                            " is free-running; only lockstep subscribers acknowledge");
  if (req.frame() != s.sent_frame || s.sent_frame < opt.first_frame)
    return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                        "AckRequest.frame: " + std::to_string(req.frame()) +
                            " is not the last frame sent to this subscription (" +
                            (s.sent_frame < opt.first_frame ? std::string("none yet")
                                                            : std::to_string(s.sent_frame)) +
                            ")");
  s.acked_frame = s.sent_frame;
  cv.notify_all();
  return grpc::Status::OK;
}

grpc::Status Server::Impl::assign_frame(const std::optional<std::int64_t>& at, int& frame) const {
  const int earliest = committed + 1;
  if (earliest >= opt.end_frame)
    return grpc::Status(grpc::StatusCode::OUT_OF_RANGE, "the session is over: no frame is left");
  if (pending_count >= opt.max_pending_commands)
    return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                        std::to_string(pending_count) +
                            " commands are waiting for their frames, the server's limit: retry "
                            "after the next frame");
  if (!at) {
    frame = earliest;
    return grpc::Status::OK;
  }
  if (*at < earliest)
    return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                        "at_frame " + std::to_string(*at) +
                            " is too early: its commands are taken; the earliest is " +
                            std::to_string(earliest));
  if (*at >= opt.end_frame || *at > std::int64_t(produced) + opt.max_command_lead)
    return grpc::Status(grpc::StatusCode::OUT_OF_RANGE,
                        "at_frame " + std::to_string(*at) + " is past the session's last frame (" +
                            std::to_string(opt.end_frame - 1) + ") or more than " +
                            std::to_string(opt.max_command_lead) + " frames ahead");
  frame = int(*at);
  return grpc::Status::OK;
}

grpc::Status Server::Impl::command_camera(const grpc::CallbackServerContext* ctx,
                                          const pb::CameraCommand& c, pb::CommandReply* reply) {
  if (grpc::Status s = check_token(ctx); !s.ok()) return s;
  const Camera* cam = world.scene().find_camera(c.camera());
  if (!cam)
    return grpc::Status(grpc::StatusCode::NOT_FOUND,
                        "CameraCommand.camera: no camera '" + c.camera().substr(0, 100) + "'");
  if (!cam->ptz)
    return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                        "CameraCommand.camera: '" + c.camera() +
                            "' is not a PTZ camera (no \"ptz\" section in the scene)");
  if (!c.has_pan() && !c.has_tilt() && !c.has_zoom())
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "CameraCommand: give at least one of pan, tilt, zoom");
  const struct {
    const char* name;
    bool has;
    double v;
    std::array<double, 2> lim;
  } axes[] = {{"pan", c.has_pan(), c.pan(), cam->ptz->pan},
              {"tilt", c.has_tilt(), c.tilt(), cam->ptz->tilt},
              {"zoom", c.has_zoom(), c.zoom(), cam->ptz->zoom}};
  for (const auto& a : axes)
    if (a.has && !(std::isfinite(a.v) && a.v >= a.lim[0] && a.v <= a.lim[1]))
      return grpc::Status(grpc::StatusCode::OUT_OF_RANGE,
                          std::string("CameraCommand.") + a.name + ": " + fmt(a.v) +
                              " is outside the camera's limits [" + fmt(a.lim[0]) + ", " +
                              fmt(a.lim[1]) + "]");
  LoggedCamera lc;
  lc.command.camera = c.camera();
  if (c.has_pan()) lc.command.pan = c.pan();
  if (c.has_tilt()) lc.command.tilt = c.tilt();
  if (c.has_zoom()) lc.command.zoom = c.zoom();
  std::lock_guard lk(m);
  int frame = 0;
  if (grpc::Status s = assign_frame(
          c.has_at_frame() ? std::optional<std::int64_t>(c.at_frame()) : std::nullopt, frame);
      !s.ok())
    return s;
  lc.command.frame = frame;
  lc.sequence = next_sequence++;
  pending[frame].emplace_back(lc);
  ++pending_count;
  reply->set_frame(frame);
  reply->set_sequence(lc.sequence);
  return grpc::Status::OK;
}

grpc::Status Server::Impl::command_person(const grpc::CallbackServerContext* ctx,
                                          const pb::PersonCommand& c, pb::CommandReply* reply) {
  if (grpc::Status st = check_token(ctx); !st.ok()) return st;
  if (c.id() < 1 || c.id() > 65535)
    return grpc::Status(
        grpc::StatusCode::INVALID_ARGUMENT,
        "PersonCommand.id: " + std::to_string(c.id()) + " is not a person id (1 .. 65535)");
  if (c.kind() != pb::PersonCommand::GOAL && c.kind() != pb::PersonCommand::VELOCITY &&
      c.kind() != pb::PersonCommand::RELEASE)
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "PersonCommand.kind: unknown kind " + std::to_string(c.kind()));
  const struct {
    const char* name;
    bool has;
    double v;
  } numbers[] = {{"x", true, c.x()},
                 {"y", true, c.y()},
                 {"head_yaw", c.has_head_yaw(), c.head_yaw()},
                 {"head_pitch", c.has_head_pitch(), c.head_pitch()},
                 {"torso_yaw", c.has_torso_yaw(), c.torso_yaw()}};
  for (const auto& n : numbers)
    if (n.has && !std::isfinite(n.v))
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          std::string("PersonCommand.") + n.name + " is not a finite number");
  if (c.kind() == pb::PersonCommand::VELOCITY && std::hypot(c.x(), c.y()) > kMaxCommandSpeed)
    return grpc::Status(grpc::StatusCode::OUT_OF_RANGE,
                        "PersonCommand: velocity " + fmt(std::hypot(c.x(), c.y())) +
                            " m/s is above the limit of " + fmt(kMaxCommandSpeed) + " m/s");
  for (const auto& n : numbers)
    if (n.has && n.name[0] != 'x' && n.name[0] != 'y' && std::abs(n.v) > kMaxCommandAngle)
      return grpc::Status(
          grpc::StatusCode::OUT_OF_RANGE,
          std::string("PersonCommand.") + n.name + ": " + fmt(n.v) + " rad is beyond a full turn");
  // Whether the id exists, the goal is reachable or the speed sane is the world's to say when
  // the command is applied (World::command_person throws naming the field): the log records the
  // refusal and a replay refuses it the same way.
  LoggedPerson lp;
  lp.id = std::uint16_t(c.id());
  lp.kind = int(c.kind());
  lp.x = c.x();
  lp.y = c.y();
  if (c.has_head_yaw()) lp.head_yaw = c.head_yaw();
  if (c.has_head_pitch()) lp.head_pitch = c.head_pitch();
  if (c.has_torso_yaw()) lp.torso_yaw = c.torso_yaw();
  std::lock_guard lk(m);
  int frame = 0;
  if (grpc::Status st = assign_frame(
          c.has_at_frame() ? std::optional<std::int64_t>(c.at_frame()) : std::nullopt, frame);
      !st.ok())
    return st;
  lp.frame = frame;
  lp.sequence = next_sequence++;
  pending[frame].emplace_back(lp);
  ++pending_count;
  reply->set_frame(frame);
  reply->set_sequence(lp.sequence);
  return grpc::Status::OK;
}

bool Server::Impl::ready(int f, Clock::time_point last_frame_at) const {
  if (f == opt.first_frame) return int(subs.size()) >= opt.wait_clients;
  for (const auto& [id, s] : subs)
    if (s->lockstep && s->sent_frame == f - 1 && s->acked_frame < f - 1) return false;
  if (f == opt.end_frame) return true;  // only the last frame's acknowledgements
  if (subs.empty()) return false;
  if (opt.max_rate > 0.0 &&
      Clock::now() < last_frame_at + std::chrono::duration<double>(1.0 / opt.max_rate))
    return false;
  return true;
}

std::vector<std::shared_ptr<Subscriber>> Server::Impl::drop_late(Clock::time_point now) {
  const auto timeout = std::chrono::duration<double>(opt.lockstep_timeout);
  std::vector<std::shared_ptr<Subscriber>> late;
  for (auto it = subs.begin(); it != subs.end();) {
    Subscriber& s = *it->second;
    if (s.lockstep && s.sent_frame == produced && s.acked_frame < produced &&
        now - s.sent_at > timeout) {
      late.push_back(it->second);
      it = subs.erase(it);
    } else {
      ++it;
    }
  }
  return late;
}

void Server::Impl::produce(int f, std::vector<Pending> commands,
                           const std::map<std::size_t, std::set<ChannelBits>>& views,
                           const std::vector<std::shared_ptr<Subscriber>>& receivers) {
  // Commands first, in sequence order, logged before they are applied.
  for (Pending& p : commands) {
    if (auto* c = std::get_if<LoggedCamera>(&p)) {
      log.camera(*c);
      try {
        world.command_camera(c->command);
      } catch (const Error& e) {
        log.refused(c->sequence, f, e.what());
      }
    } else {
      auto& pc = std::get<LoggedPerson>(p);
      log.person(pc);
      try {
        apply_person_command(world, pc);
      } catch (const Error& e) {
        log.refused(pc.sequence, f, e.what());
      }
    }
  }
  const FrameContent content = world.people_at(f);
  // Every PTZ camera steps every frame, watched or not (ptz_at integrates forward from the
  // last frame asked: one step, never a rewind), and says whether it moved since frame f - 1.
  std::map<std::size_t, PtzState> poses;
  std::set<std::size_t> moved;
  for (std::size_t i = 0; i < served.size(); ++i) {
    if (!served[i].ptz) continue;
    const PtzState now = world.ptz_at(served[i].id, f);
    const auto prev = last_pose.find(i);
    const PtzState before = prev != last_pose.end() ? prev->second : PtzState{};
    if (now.pan != before.pan || now.tilt != before.tilt || now.zoom != before.zoom)
      moved.insert(i);
    poses[i] = now;
    last_pose[i] = now;
  }
  LoggedFrame lf{f, {}};
  for (const auto& [camera, sets] : views) {
    ChannelBits all = 0;
    for (ChannelBits b : sets) all |= b;
    lf.views.emplace_back(served[camera].id, all);
  }
  log.frame(lf);
  std::map<std::pair<std::size_t, ChannelBits>, grpc::ByteBuffer> buffers;
  for (const auto& [camera, sets] : views) {
    ChannelBits all = 0;
    for (ChannelBits b : sets) all |= b;
    const std::string& id = served[camera].id;
    Camera cam = world.camera_at(id, f);
    if (opt.width > 0) cam = cam.resized(opt.width, opt.height);
    FrameMeta meta{f, f / world.scene().fps, &cam, {}, false};
    if (cam.ptz) {
      meta.pose = poses.at(camera);
      meta.moved = moved.count(camera) != 0;
    }
    FrameBuffers fb;
    if (render_channels(all) != 0) {
      RenderOptions ro;
      ro.channels = render_channels(all);
      ro.threads = opt.threads;
      fb = world.render(renderer, content, cam, ro);
      std::lock_guard lk(m);
      ++view_stats[camera].frames_rendered;
    }
    {
      std::lock_guard lk(m);
      view_stats[camera].buffers_serialized += sets.size();
    }
    for (ChannelBits b : sets)
      buffers.emplace(
          std::make_pair(camera, b),
          shared_buffer(std::make_shared<const std::string>(encode_frame(meta, fb, b))));
  }
  std::vector<std::pair<std::shared_ptr<Subscriber>, grpc::ByteBuffer>> out;
  {
    std::lock_guard lk(m);
    produced = f;
    const auto now = Clock::now();
    for (const auto& s : receivers) {
      if (!subs.count(s->id)) continue;  // gone meanwhile
      const auto b = buffers.find({s->camera, s->bits});
      if (b == buffers.end()) continue;
      s->sent_frame = f;
      s->sent_at = now;
      ++view_stats[s->camera].frames_delivered;
      out.emplace_back(s, b->second);
    }
    cv.notify_all();
  }
  for (auto& [s, b] : out) deliver(*s, std::move(b));
}

void Server::Impl::end_streams(const grpc::Status& status) {
  std::vector<std::shared_ptr<Subscriber>> all;
  {
    std::lock_guard lk(m);
    over = true;
    for (const auto& [id, s] : subs) all.push_back(s);
  }
  for (const auto& s : all) request_finish(*s, status, false);
}

Server::Server(World& world, Renderer& renderer, ServeOptions options, SessionIdentity identity) {
  if (!options.allow_remote && !is_loopback_address(options.listen))
    throw Error("--listen " + options.listen +
                ": not a loopback address; the protocol is not encrypted (docs/serve.md): pass "
                "--allow-remote to listen there anyway");
  if (!(options.first_frame >= 0 && options.end_frame > options.first_frame))
    throw Error("serve: the session's frames [" + std::to_string(options.first_frame) + ", " +
                std::to_string(options.end_frame) + ") are empty");
  if (options.wait_clients < 1) throw Error("--wait-clients must be >= 1");
  if (!(options.lockstep_timeout > 0.0 && options.lockstep_timeout <= 86400.0))
    throw Error("--lockstep-timeout must be in (0, 86400] seconds");
  if (options.threads < 1) options.threads = 1;
  impl_ = std::make_unique<Impl>(world, renderer, std::move(options), std::move(identity));
  for (const Camera& c : world.scene().cameras) {
    impl_->served.push_back(impl_->opt.width > 0 ? c.resized(impl_->opt.width, impl_->opt.height)
                                                 : c);
    impl_->view_stats.push_back(ViewStats{c.id});
    impl_->skipped.push_back(0);
  }
}

namespace {

using CamerasBase = pb::Cameras::WithRawCallbackMethod_Subscribe<pb::Cameras::CallbackService>;

class CamerasService final : public CamerasBase {
 public:
  explicit CamerasService(Server::Impl* s) : s_(s) {}
  grpc::ServerUnaryReactor* GetInfo(grpc::CallbackServerContext* ctx, const pb::InfoRequest*,
                                    pb::Info* out) override {
    auto* r = ctx->DefaultReactor();
    r->Finish(s_->info(out));
    return r;
  }
  grpc::ServerWriteReactor<grpc::ByteBuffer>* Subscribe(grpc::CallbackServerContext* ctx,
                                                        const grpc::ByteBuffer* req) override {
    return s_->subscribe(ctx, req);
  }
  grpc::ServerUnaryReactor* Ack(grpc::CallbackServerContext* ctx, const pb::AckRequest* req,
                                pb::AckReply*) override {
    auto* r = ctx->DefaultReactor();
    r->Finish(s_->ack(*req));
    return r;
  }
  grpc::ServerUnaryReactor* CommandCamera(grpc::CallbackServerContext* ctx,
                                          const pb::CameraCommand* req,
                                          pb::CommandReply* reply) override {
    auto* r = ctx->DefaultReactor();
    r->Finish(s_->command_camera(ctx, *req, reply));
    return r;
  }

 private:
  Server::Impl* s_;
};

class CharactersService final : public pb::Characters::CallbackService {
 public:
  explicit CharactersService(Server::Impl* s) : s_(s) {}
  grpc::ServerUnaryReactor* CommandPerson(grpc::CallbackServerContext* ctx,
                                          const pb::PersonCommand* req,
                                          pb::CommandReply* reply) override {
    auto* r = ctx->DefaultReactor();
    r->Finish(s_->command_person(ctx, *req, reply));
    return r;
  }

 private:
  Server::Impl* s_;
};

}  // namespace

void Server::start() {
  Impl& s = *impl_;
  s.log.open(s.opt.log, s.identity, s.opt.first_frame, s.opt.end_frame);
  s.cameras_service = std::make_unique<CamerasService>(&s);
  s.characters_service = std::make_unique<CharactersService>(&s);
  grpc::ServerBuilder builder;
  builder.AddListeningPort(s.opt.listen, grpc::InsecureServerCredentials(), &s.port);
  builder.RegisterService(s.cameras_service.get());
  builder.RegisterService(s.characters_service.get());
  builder.SetMaxReceiveMessageSize(kMaxRequestBytes);
  s.grpc_server = builder.BuildAndStart();
  if (!s.grpc_server || s.port == 0)
    throw Error("--listen " + s.opt.listen + ": cannot listen there (in use, or not an address)");
}

int Server::port() const {
  return impl_->port;
}

int Server::frames_produced() const {
  std::lock_guard lk(impl_->m);
  return impl_->produced - impl_->opt.first_frame + 1;
}

ServerStats Server::stats() const {
  ServerStats out;
  {
    std::lock_guard lk(impl_->m);
    out.views = impl_->view_stats;
  }
  std::lock_guard st(impl_->stats_mu);
  for (std::size_t i = 0; i < out.views.size(); ++i)
    out.views[i].frames_skipped = impl_->skipped[i];
  out.max_buffers_held = impl_->max_buffers_held;
  return out;
}

void Server::stop() {
  std::lock_guard lk(impl_->m);
  impl_->stopping = true;
  impl_->cv.notify_all();
}

void Server::run() {
  Impl& s = *impl_;
  if (!s.grpc_server) throw Error("serve: run() before start()");
  s.world.people_at(s.opt.first_frame);
  if (s.opt.first_frame > 0)
    for (std::size_t i = 0; i < s.served.size(); ++i)
      if (s.served[i].ptz) s.last_pose[i] = s.world.ptz_at(s.served[i].id, s.opt.first_frame - 1);
  auto last_frame_at = Clock::now() - std::chrono::hours(1);
  try {
    for (int f = s.opt.first_frame; f <= s.opt.end_frame; ++f) {
      std::vector<Impl::Pending> commands;
      std::map<std::size_t, std::set<ChannelBits>> views;
      std::vector<std::shared_ptr<Subscriber>> receivers;
      {
        std::unique_lock lk(s.m);
        for (;;) {
          if (s.stopping) break;
          if (const auto late = s.drop_late(Clock::now()); !late.empty()) {
            // Ended outside the lock: gRPC may run a stream's reactions on this thread.
            lk.unlock();
            for (const auto& sub : late)
              Impl::request_finish(
                  *sub,
                  grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                               "lockstep: frame " + std::to_string(sub->sent_frame) +
                                   " was not acknowledged within " + fmt(s.opt.lockstep_timeout) +
                                   " s; dropped"),
                  true);
            lk.lock();
            continue;
          }
          if (s.ready(f, last_frame_at)) break;
          s.cv.wait_for(lk, kPollInterval);
        }
        if (s.stopping || f == s.opt.end_frame) break;
        s.committed = f;
        if (auto it = s.pending.find(f); it != s.pending.end()) {
          commands = std::move(it->second);
          s.pending_count -= int(commands.size());
          s.pending.erase(it);
        }
        for (const auto& [id, sub] : s.subs) {
          views[sub->camera].insert(sub->bits);
          receivers.push_back(sub);
        }
      }
      last_frame_at = Clock::now();
      s.produce(f, std::move(commands), views, receivers);
    }
  } catch (const std::exception& e) {
    s.end_streams(grpc::Status(grpc::StatusCode::INTERNAL, std::string("server: ") + e.what()));
    s.grpc_server->Shutdown(std::chrono::system_clock::now() + kShutdownGrace);
    throw;
  }
  s.end_streams(grpc::Status::OK);
  s.grpc_server->Shutdown(std::chrono::system_clock::now() + kShutdownGrace);
}

Server::~Server() {
  if (impl_ && impl_->grpc_server) {
    impl_->end_streams(grpc::Status(grpc::StatusCode::UNAVAILABLE, "server stopped"));
    impl_->grpc_server->Shutdown(std::chrono::system_clock::now() + kShutdownGrace);
    impl_->grpc_server->Wait();
    impl_->grpc_server.reset();
  }
}

}  // namespace synmov::serve
