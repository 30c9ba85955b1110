// serve/: the server through real gRPC clients on loopback. Every call has a deadline, so a
// regression that hangs fails in seconds instead of stalling CI.
#include <doctest/doctest.h>
#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include <synmov/raster.h>
#include <synmov/serve.h>

#include "synmov_serve/v1/serve.grpc.pb.h"

namespace {

namespace pb = synmov::serve::v1;
namespace sv = synmov::serve;
using namespace std::chrono_literals;

constexpr int kW = 64, kH = 48;
const char* const kToken = "secret";

synmov::Scene test_scene() {
  nlohmann::json j = nlohmann::json::parse(synmov::builtin_museum_json());
  j["cameras"][0]["ptz"] = {{"pan_deg", {-90, 90}}, {"tilt_deg", {-30, 20}}, {"zoom", {1, 4}},
                            {"pan_speed_deg", 40},  {"tilt_speed_deg", 20},  {"zoom_speed", 1}};
  return synmov::parse_scene(j.dump(), "serve_test_scene.json");
}
// No bake: the tests are about the server, and frames stay exact without it.
synmov::WorldOptions world_options() {
  return {true, 1, true, 0.0, ""};
}

std::filesystem::path temp_path(const std::string& name) {
  const auto dir = std::filesystem::path(SYNMOV_BINARY_DIR) / "tests" / "serve_tmp";
  std::filesystem::create_directories(dir);
  return dir / name;
}

sv::ServeOptions options(int frames) {
  sv::ServeOptions o;
  o.listen = "127.0.0.1:0";
  o.token = kToken;
  o.first_frame = 0;
  o.end_frame = frames;
  o.width = kW;
  o.height = kH;
  o.lockstep_timeout = 5.0;
  return o;
}

// How long a test waits for a session to end after its clients are done, and how often it looks.
constexpr std::chrono::seconds kSessionEndLimit{60};
constexpr std::chrono::milliseconds kSessionEndPoll{5};

// A server running its session on its own thread.
struct Session {
  synmov::World world;
  std::unique_ptr<synmov::Renderer> renderer;
  sv::Server server;
  std::thread thread;
  std::string address;
  std::exception_ptr error;

  explicit Session(const sv::ServeOptions& o)
      : world(test_scene(), world_options()),
        renderer(synmov::make_software_renderer()),
        server(world, *renderer, o, sv::SessionIdentity{"", "test", world.scene().seed, "{}"}) {
    server.start();
    address = "127.0.0.1:" + std::to_string(server.port());
    thread = std::thread([this] {
      try {
        server.run();
      } catch (...) {
        error = std::current_exception();
      }
      done = true;
    });
  }
  // Waits for the session to end, at most kSessionEndLimit: a session whose clients all went
  // away early (a stream ended by its deadline, say) waits for new ones for good, so the test
  // then stops the server and fails instead of hanging.
  void join() {
    const auto until = std::chrono::steady_clock::now() + kSessionEndLimit;
    while (!done && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(kSessionEndPoll);
    if (!done) {
      FAIL_CHECK("the session did not end within " << kSessionEndLimit.count()
                                                   << " s of its last client frame; stopped");
      server.stop();
    }
    if (thread.joinable()) thread.join();
    if (error) std::rethrow_exception(error);
  }
  std::atomic<bool> done{false};
  ~Session() {
    server.stop();
    if (thread.joinable()) thread.join();
  }
};

std::shared_ptr<grpc::Channel> connect(const std::string& address) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  return grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args);
}

void deadline(grpc::ClientContext& ctx, std::chrono::milliseconds d = 20000ms) {
  ctx.set_deadline(std::chrono::system_clock::now() + d);
}

// One subscriber's stream.
struct Viewer {
  grpc::ClientContext ctx;
  std::unique_ptr<grpc::ClientReader<pb::ViewMessage>> reader;
  pb::Subscribed subscribed;
  bool ok = false;

  // `limit`: the stream's deadline, for the whole session it watches.
  Viewer(pb::Cameras::Stub& stub, const std::string& camera, std::vector<pb::Channel> channels,
         pb::Mode mode = pb::LOCKSTEP, std::chrono::milliseconds limit = 20000ms) {
    deadline(ctx, limit);
    pb::SubscribeRequest req;
    req.set_camera(camera);
    for (pb::Channel c : channels) req.add_channels(c);
    req.set_mode(mode);
    reader = stub.Subscribe(&ctx, req);
    pb::ViewMessage m;
    ok = reader->Read(&m) && m.has_subscribed();
    if (ok) subscribed = m.subscribed();
  }
  bool next(pb::Frame& f) {
    pb::ViewMessage m;
    if (!reader->Read(&m)) return false;
    f = m.frame();
    return m.has_frame();
  }
};

grpc::Status ack(pb::Cameras::Stub& stub, std::uint64_t sub, std::int64_t frame) {
  grpc::ClientContext ctx;
  deadline(ctx, 5000ms);
  pb::AckRequest req;
  req.set_subscription(sub);
  req.set_frame(frame);
  pb::AckReply rep;
  return stub.Ack(&ctx, req, &rep);
}

grpc::Status command(pb::Cameras::Stub& stub, const pb::CameraCommand& c, pb::CommandReply* rep,
                     const char* token = kToken) {
  grpc::ClientContext ctx;
  deadline(ctx, 5000ms);
  if (token) ctx.AddMetadata("synmov-token", token);
  return stub.CommandCamera(&ctx, c, rep);
}

// Reads every frame of a lockstep view, acknowledging each after `delay`.
std::vector<pb::Frame> read_all(pb::Cameras::Stub& stub, Viewer& v,
                                std::chrono::milliseconds delay = 0ms) {
  std::vector<pb::Frame> frames;
  pb::Frame f;
  while (v.next(f)) {
    frames.push_back(f);
    std::this_thread::sleep_for(delay);
    if (!ack(stub, v.subscribed.subscription(), f.frame()).ok()) break;
  }
  return frames;
}

std::string rgb_of(synmov::World& world, synmov::Renderer& r, const std::string& camera, int f) {
  synmov::Camera c = world.camera_at(camera, f).resized(kW, kH);
  synmov::RenderOptions ro;
  ro.channels = synmov::kChannelRgb;
  const synmov::FrameBuffers fb = world.render(r, world.people_at(f), c, ro);
  return std::string(reinterpret_cast<const char*>(fb.rgb.pixels.data()), fb.rgb.pixels.size());
}

// This process's resident memory in bytes (Linux /proc/self/status VmRSS, in kB), 0 if unknown.
std::size_t resident_bytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::size_t(std::stoull(line.substr(6))) * 1024;
  return 0;
}

}  // namespace

TEST_SUITE("serve") {
  TEST_CASE("loopback addresses are told from others, and others are refused by default") {
    CHECK(sv::is_loopback_address("127.0.0.1:5"));
    CHECK(sv::is_loopback_address("127.4.5.6:0"));
    CHECK(sv::is_loopback_address("localhost:80"));
    CHECK(sv::is_loopback_address("[::1]:80"));
    CHECK(!sv::is_loopback_address("0.0.0.0:80"));
    CHECK(!sv::is_loopback_address("128.0.0.1:80"));
    CHECK(!sv::is_loopback_address("127.0.0.1.evil:80"));
    CHECK(!sv::is_loopback_address("[::]:80"));
    CHECK(!sv::is_loopback_address("127.0.0.256:80"));
    synmov::World world(test_scene(), world_options());
    auto r = synmov::make_software_renderer();
    sv::ServeOptions o = options(2);
    o.listen = "0.0.0.0:0";
    CHECK_THROWS_WITH_AS(sv::Server(world, *r, o, {}), doctest::Contains("--allow-remote"),
                         synmov::Error);
    o.allow_remote = true;
    CHECK_NOTHROW(sv::Server(world, *r, o, {}));
  }

  TEST_CASE("channel names and bits round-trip and an unknown name is an error naming it") {
    CHECK(sv::channel_bits(sv::channel_names(31)) == 31u);
    CHECK(sv::channel_names(sv::kServeDepth | sv::kServeCalibration) ==
          std::vector<std::string>{"depth", "calibration"});
    CHECK_THROWS_WITH_AS(sv::channel_bits({"rgb", "infrared"}), doctest::Contains("'infrared'"),
                         synmov::Error);
  }

  TEST_CASE("two lockstep clients on one view get every frame, the same bytes, as rendered") {
    sv::ServeOptions o = options(6);
    o.wait_clients = 2;
    Session s(o);
    auto ch = connect(s.address);
    auto stub = pb::Cameras::NewStub(ch);
    const std::string cam = s.world.scene().cameras[1].id;
    std::vector<pb::Frame> fast, slow;
    std::thread a([&] {
      Viewer v(*stub, cam, {pb::RGB, pb::DEPTH, pb::IDS});
      REQUIRE(v.ok);
      fast = read_all(*stub, v);
    });
    std::thread b([&] {
      Viewer v(*stub, cam, {pb::IDS, pb::RGB, pb::DEPTH, pb::RGB});  // same set, other order
      REQUIRE(v.ok);
      slow = read_all(*stub, v, 30ms);  // a slow client misses nothing
    });
    a.join();
    b.join();
    s.join();
    REQUIRE(fast.size() == 6);
    REQUIRE(slow.size() == 6);
    synmov::World reference(test_scene(), world_options());
    auto r = synmov::make_software_renderer();
    for (int f = 0; f < 6; ++f) {
      CHECK(fast[f].frame() == f);
      CHECK(fast[f].time() == f / s.world.scene().fps);
      CHECK(fast[f].SerializeAsString() == slow[f].SerializeAsString());
      CHECK(fast[f].rgb().width() == kW);
      CHECK(fast[f].depth().data().size() == std::size_t(kW * kH * 4));
      CHECK(fast[f].ids().dtype() == pb::UINT16);
      CHECK(fast[f].rgb().data() == rgb_of(reference, *r, cam, f));
    }
  }

  TEST_CASE("a PTZ command takes effect at its frame, is logged, and the log replays the frames") {
    const auto log = temp_path("ptz_session.log");
    sv::ServeOptions o = options(8);
    o.log = log;
    std::vector<pb::Frame> frames;
    std::string cam;
    {
      Session s(o);
      cam = s.world.scene().cameras[0].id;
      auto stub = pb::Cameras::NewStub(connect(s.address));
      Viewer v(*stub, cam, {pb::RGB, pb::CALIBRATION});
      REQUIRE(v.ok);
      pb::Frame f;
      while (v.next(f)) {
        frames.push_back(f);
        if (f.frame() == 2) {
          pb::CameraCommand c;
          c.set_camera(cam);
          c.set_pan(0.5);
          c.set_zoom(1.5);
          c.set_at_frame(4);
          pb::CommandReply rep;
          REQUIRE(command(*stub, c, &rep).ok());
          CHECK(rep.frame() == 4);
          pb::CameraCommand t;  // no frame named: the next one
          t.set_camera(cam);
          t.set_tilt(-0.1);
          REQUIRE(command(*stub, t, &rep).ok());
          CHECK(rep.frame() == 3);
          c.set_at_frame(2);  // already made
          CHECK(command(*stub, c, &rep).error_code() == grpc::StatusCode::FAILED_PRECONDITION);
        }
        REQUIRE(ack(*stub, v.subscribed.subscription(), f.frame()).ok());
      }
      CHECK(v.reader->Finish().ok());
      s.join();
    }
    REQUIRE(frames.size() == 8);
    CHECK(!frames[2].calibration().moved());
    CHECK(frames[3].calibration().moved());
    CHECK(frames[3].calibration().pan() == 0.0);
    CHECK(frames[4].calibration().pan() > 0.0);
    CHECK(frames[4].calibration().zoom() > 1.0);
    CHECK(frames[5].calibration().fx() > frames[2].calibration().fx());

    const sv::SessionLog sl = sv::read_session_log(log);
    CHECK(sl.first_frame == 0);
    CHECK(sl.end_frame == 8);
    synmov::World replay(test_scene(), world_options());
    auto r = synmov::make_software_renderer();
    int commands = 0, produced = 0;
    for (const sv::LogEvent& ev : sl.events) {
      if (const auto* c = std::get_if<sv::LoggedCamera>(&ev)) {
        ++commands;
        replay.command_camera(c->command);
      } else if (const auto* f = std::get_if<sv::LoggedFrame>(&ev)) {
        REQUIRE(f->views.size() == 1);
        CHECK(f->views[0].second == (sv::kServeRgb | sv::kServeCalibration));
        CHECK(frames[f->frame].rgb().data() == rgb_of(replay, *r, cam, f->frame));
        ++produced;
      }
    }
    CHECK(commands == 2);
    CHECK(produced == 8);
    // The frames that moved differ from the unmoved camera's (the command was not a no-op).
    synmov::World still(test_scene(), world_options());
    CHECK(frames[6].rgb().data() != rgb_of(still, *r, cam, 6));
  }

  TEST_CASE("bad requests get a status naming what is wrong, and the server goes on") {
    sv::ServeOptions o = options(3);
    o.max_pending_commands = 20;
    Session s(o);
    auto ch = connect(s.address);
    auto stub = pb::Cameras::NewStub(ch);
    {
      Viewer v(*stub, "no_such_camera", {pb::RGB});
      CHECK(!v.ok);
      const grpc::Status st = v.reader->Finish();
      CHECK(st.error_code() == grpc::StatusCode::NOT_FOUND);
      CHECK(st.error_message().find("no_such_camera") != std::string::npos);
    }
    {
      Viewer v(*stub, s.world.scene().cameras[1].id, {});
      CHECK(!v.ok);
      CHECK(v.reader->Finish().error_code() == grpc::StatusCode::INVALID_ARGUMENT);
    }
    {
      Viewer v(*stub, s.world.scene().cameras[1].id, {pb::Channel(77)});
      CHECK(!v.ok);
      CHECK(v.reader->Finish().error_code() == grpc::StatusCode::INVALID_ARGUMENT);
    }
    CHECK(ack(*stub, 12345, 0).error_code() == grpc::StatusCode::NOT_FOUND);
    pb::CameraCommand c;
    c.set_camera(s.world.scene().cameras[0].id);
    c.set_pan(0.1);
    pb::CommandReply rep;
    CHECK(command(*stub, c, &rep, nullptr).error_code() == grpc::StatusCode::UNAUTHENTICATED);
    CHECK(command(*stub, c, &rep, "wrong").error_code() == grpc::StatusCode::UNAUTHENTICATED);
    c.set_pan(2.0);  // beyond 90 degrees
    CHECK(command(*stub, c, &rep).error_code() == grpc::StatusCode::OUT_OF_RANGE);
    c.set_pan(std::nan(""));
    CHECK(command(*stub, c, &rep).error_code() == grpc::StatusCode::OUT_OF_RANGE);
    c.set_camera(s.world.scene().cameras[1].id);
    c.set_pan(0.1);
    CHECK(command(*stub, c, &rep).error_code() == grpc::StatusCode::FAILED_PRECONDITION);
    c.set_camera(s.world.scene().cameras[0].id);
    c.set_at_frame(1000);  // past the session
    CHECK(command(*stub, c, &rep).error_code() == grpc::StatusCode::OUT_OF_RANGE);
    // A flood: the pending commands are bounded; the excess is refused, not queued.
    c.set_at_frame(2);
    int accepted = 0, refused = 0;
    for (int i = 0; i < 60; ++i) {
      const grpc::Status st = command(*stub, c, &rep);
      if (st.ok()) ++accepted;
      if (st.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) ++refused;
    }
    CHECK(accepted == 20);
    CHECK(refused == 40);
    {
      auto chars = pb::Characters::NewStub(ch);
      const auto person = [&](pb::PersonCommand pc, const char* token = kToken) {
        grpc::ClientContext ctx;
        deadline(ctx, 5000ms);
        if (token) ctx.AddMetadata("synmov-token", token);
        pb::CommandReply r2;
        return chars->CommandPerson(&ctx, pc, &r2);
      };
      pb::PersonCommand pc;
      pc.set_id(1);
      pc.set_kind(pb::PersonCommand::VELOCITY);
      pc.set_x(50.0);  // m/s
      CHECK(person(pc).error_code() == grpc::StatusCode::OUT_OF_RANGE);
      pc.set_x(std::nan(""));
      CHECK(person(pc).error_code() == grpc::StatusCode::INVALID_ARGUMENT);
      pc.set_x(0.5);
      CHECK(person(pc, nullptr).error_code() == grpc::StatusCode::UNAUTHENTICATED);
      pc.set_head_yaw(20.0);
      CHECK(person(pc).error_code() == grpc::StatusCode::OUT_OF_RANGE);
      pc.set_id(0);
      CHECK(person(pc).error_code() == grpc::StatusCode::INVALID_ARGUMENT);
    }
    // And frames are still served to a good client.
    Viewer v(*stub, s.world.scene().cameras[0].id, {pb::IDS});
    REQUIRE(v.ok);
    CHECK(read_all(*stub, v).size() == 3);
    s.join();
  }

  TEST_CASE("a character client drives a person from the frame the server names, as logged") {
    const auto log = temp_path("person_session.log");
    sv::ServeOptions o = options(12);
    o.log = log;
    std::vector<pb::Frame> frames;
    std::uint16_t guard = 1;  // the first placed person: after every group member
    std::string cam;
    {
      Session s(o);
      for (const synmov::VisitorGroup& g : s.world.scene().groups) guard += std::uint16_t(g.size);
      cam = s.world.scene().cameras[0].id;
      auto ch = connect(s.address);
      auto stub = pb::Cameras::NewStub(ch);
      auto chars = pb::Characters::NewStub(ch);
      Viewer v(*stub, cam, {pb::RGB, pb::IDS});
      REQUIRE(v.ok);
      pb::Frame f;
      while (v.next(f)) {
        frames.push_back(f);
        if (f.frame() == 1 || f.frame() == 2) {
          grpc::ClientContext ctx;
          deadline(ctx, 5000ms);
          ctx.AddMetadata("synmov-token", kToken);
          pb::PersonCommand pc;
          pc.set_id(f.frame() == 1 ? guard : 9999);  // 9999: no such person
          pc.set_kind(pb::PersonCommand::VELOCITY);
          pc.set_x(0.0);
          pc.set_y(-0.8);
          pc.set_head_yaw(0.4);
          pc.set_at_frame(f.frame() + 2);
          pb::CommandReply rep;
          REQUIRE(chars->CommandPerson(&ctx, pc, &rep).ok());
          CHECK(rep.frame() == f.frame() + 2);
        }
        REQUIRE(ack(*stub, v.subscribed.subscription(), f.frame()).ok());
      }
      s.join();
      CHECK(s.world.driven_people() == std::vector<std::uint16_t>{guard});
    }
    REQUIRE(frames.size() == 12);
    const sv::SessionLog sl = sv::read_session_log(log);
    synmov::World replay(test_scene(), world_options());
    synmov::World undriven(test_scene(), world_options());
    auto r = synmov::make_software_renderer();
    int persons = 0;
    replay.people_at(0);
    for (const sv::LogEvent& ev : sl.events) {
      if (const auto* p = std::get_if<sv::LoggedPerson>(&ev)) {
        ++persons;
        if (p->id == guard) {
          CHECK(p->frame == 3);
          sv::apply_person_command(replay, *p);
        } else {
          CHECK_THROWS_AS(sv::apply_person_command(replay, *p), synmov::Error);
        }
      } else if (const auto* f = std::get_if<sv::LoggedFrame>(&ev)) {
        CHECK(frames[f->frame].rgb().data() == rgb_of(replay, *r, cam, f->frame));
      }
    }
    CHECK(persons == 2);
    std::ifstream in(log);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    CHECK(text.find("\"refused\":") != std::string::npos);  // the unknown person, with why
    CHECK(replay.driven_people() == std::vector<std::uint16_t>{guard});
    // Driven, the guard is elsewhere than on its route by the end.
    const auto where = [&](synmov::World& w) {
      for (const synmov::PersonState& p : w.people_at(11).people)
        if (p.id == guard) return p.position;
      FAIL("the guard is not in the frame");
      return glm::dvec2(0.0);
    };
    CHECK(glm::length(where(replay) - where(undriven)) > 0.1);
  }

  TEST_CASE("a lockstep client that stops acknowledging is dropped after the timeout") {
    sv::ServeOptions o = options(5);
    o.wait_clients = 2;
    o.lockstep_timeout = 0.3;
    Session s(o);
    auto stub = pb::Cameras::NewStub(connect(s.address));
    const std::string cam = s.world.scene().cameras[2].id;
    grpc::Status dropped;
    std::vector<pb::Frame> good;
    std::thread quiet([&] {
      Viewer v(*stub, cam, {pb::IDS});
      REQUIRE(v.ok);
      pb::Frame f;
      while (v.next(f)) {
      }  // reads, never acknowledges
      dropped = v.reader->Finish();
    });
    std::thread a([&] {
      Viewer v(*stub, cam, {pb::IDS});
      REQUIRE(v.ok);
      good = read_all(*stub, v);
    });
    a.join();
    quiet.join();
    s.join();
    CHECK(good.size() == 5);
    CHECK(dropped.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED);
    CHECK(dropped.error_message().find("not acknowledged") != std::string::npos);
  }

  TEST_CASE("a client that never reads and one that disconnects mid-stream hold nobody up") {
    sv::ServeOptions o = options(12);
    o.width = 320;  // frames of ~700 kB: far past HTTP/2's windows, so the writes do block
    o.height = 240;
    o.wait_clients = 3;
    o.lockstep_timeout = 30.0;  // the test would time out if anyone waited for these two
    Session s(o);
    auto stub = pb::Cameras::NewStub(connect(s.address));
    auto other = pb::Cameras::NewStub(connect(s.address));  // its own connection
    const std::string cam = s.world.scene().cameras[1].id;
    Viewer stuck(*other, cam, {pb::RGB, pb::DEPTH, pb::IDS}, pb::FREE_RUN);  // never reads
    REQUIRE(stuck.ok);
    std::thread leaver([&] {
      Viewer v(*stub, cam, {pb::RGB, pb::DEPTH, pb::IDS});
      REQUIRE(v.ok);
      pb::Frame f;
      REQUIRE(v.next(f));
      v.ctx.TryCancel();  // gone without a word, its frame unacknowledged
    });
    std::vector<pb::Frame> good;
    const auto t0 = std::chrono::steady_clock::now();
    std::thread a([&] {
      Viewer v(*stub, cam, {pb::RGB, pb::DEPTH, pb::IDS});
      REQUIRE(v.ok);
      good = read_all(*stub, v);
    });
    a.join();
    leaver.join();
    CHECK(good.size() == 12);
    CHECK(std::chrono::steady_clock::now() - t0 < 20s);
    s.join();
    stuck.ctx.TryCancel();
  }

  TEST_CASE("many clients on one view all get the same frames") {
    constexpr int kClients = 24;
    sv::ServeOptions o = options(3);
    o.wait_clients = kClients;
    Session s(o);
    auto stub = pb::Cameras::NewStub(connect(s.address));
    const std::string cam = s.world.scene().cameras[3].id;
    std::vector<std::vector<pb::Frame>> got(kClients);
    std::vector<std::thread> ts;
    for (int i = 0; i < kClients; ++i)
      ts.emplace_back([&, i] {
        Viewer v(*stub, cam, {pb::RGB, pb::LABELS});
        REQUIRE(v.ok);
        got[i] = read_all(*stub, v);
      });
    for (auto& t : ts) t.join();
    s.join();
    for (int i = 0; i < kClients; ++i) {
      REQUIRE(got[i].size() == 3);
      for (int f = 0; f < 3; ++f)
        CHECK(got[i][f].SerializeAsString() == got[0][f].SerializeAsString());
    }
    CHECK(got[0][2].labels().data().size() == std::size_t(kW * kH));
  }

  TEST_CASE("a view is rendered once per frame and serialized once per distinct channel set") {
    // 8 subscribers on one view, in two channel sets (5 + 3): a server that rendered or encoded
    // per subscriber would count 8 renders or 8 serializations a frame, not 1 and 2.
    constexpr int kFrames = 4, kA = 5, kB = 3;
    sv::ServeOptions o = options(kFrames);
    o.wait_clients = kA + kB;
    Session s(o);
    auto stub = pb::Cameras::NewStub(connect(s.address));
    const std::size_t view = 2;
    const std::string cam = s.world.scene().cameras[view].id;
    std::vector<std::size_t> got(kA + kB);
    std::vector<std::thread> ts;
    for (int i = 0; i < kA + kB; ++i)
      ts.emplace_back([&, i] {
        const auto channels = i < kA ? std::vector<pb::Channel>{pb::RGB, pb::DEPTH}
                                     : std::vector<pb::Channel>{pb::IDS, pb::CALIBRATION};
        Viewer v(*stub, cam, channels);
        REQUIRE(v.ok);
        got[i] = read_all(*stub, v).size();
      });
    for (auto& t : ts) t.join();
    s.join();
    for (std::size_t n : got) CHECK(n == kFrames);
    const sv::ServerStats st = s.server.stats();
    REQUIRE(st.views.size() == s.world.scene().cameras.size());
    for (std::size_t c = 0; c < st.views.size(); ++c) {
      const sv::ViewStats& v = st.views[c];
      CHECK(v.camera == s.world.scene().cameras[c].id);
      const bool watched = c == view;
      CHECK(v.frames_rendered == (watched ? kFrames : 0));
      CHECK(v.buffers_serialized == (watched ? kFrames * 2 : 0));
      CHECK(v.frames_delivered == (watched ? kFrames * (kA + kB) : 0));
      CHECK(v.frames_skipped == 0);  // lockstep: every frame is written
    }
    CHECK(st.max_buffers_held >= 1);
    CHECK(st.max_buffers_held <= 2);
  }

  TEST_CASE("a free-running client that never reads holds at most two shared frame buffers") {
    // 640x480 rgb + depth + ids: 2.76 MB a frame (0.92 rgb, 1.23 depth, 0.61 ids). A server that
    // queued frames for the client that never reads would hold kFrames of them (tens of MB);
    // this one holds the frame being written (stuck in HTTP/2's flow-control window) and the
    // newest, both references to the view's one buffer that the lockstep client also gets, and
    // the frames HTTP/2's window let through before the writes blocked (a few) were written.
    constexpr int kFrames = 24, kWarm = 8;
    constexpr double kFrameMB = 640.0 * 480 * (3 + 4 + 2) / 1e6;
    sv::ServeOptions o = options(kFrames);
    o.width = 640;
    o.height = 480;
    o.wait_clients = 2;
    o.lockstep_timeout = 30.0;
    Session s(o);
    auto stuck_stub = pb::Cameras::NewStub(connect(s.address));  // its own connection
    auto stub = pb::Cameras::NewStub(connect(s.address));
    const std::string cam = s.world.scene().cameras[1].id;
    // 24 frames of 640x480 take about 45 s in an unoptimised build: the streams' deadlines are
    // far past that (the default 20 s ended both streams mid-session there).
    constexpr std::chrono::milliseconds kLimit = 240000ms;
    Viewer stuck(*stuck_stub, cam, {pb::RGB, pb::DEPTH, pb::IDS}, pb::FREE_RUN,
                 kLimit);  // never reads
    REQUIRE(stuck.ok);
    Viewer v(*stub, cam, {pb::RGB, pb::DEPTH, pb::IDS}, pb::LOCKSTEP, kLimit);
    REQUIRE(v.ok);
    // RSS after kWarm frames (gRPC's and the allocator's pools warmed) and at the end.
    std::size_t rss_warm = 0;
    int n = 0;
    pb::Frame f;
    while (v.next(f)) {
      ++n;
      if (n == kWarm) rss_warm = resident_bytes();
      REQUIRE(ack(*stub, v.subscribed.subscription(), f.frame()).ok());
    }
    const std::size_t rss_end = resident_bytes();
    REQUIRE(n == kFrames);
    s.join();
    const sv::ServerStats st = s.server.stats();
    CHECK(st.max_buffers_held == 2);
    CHECK(st.views[1].frames_delivered == std::uint64_t(2 * kFrames));
    // Frames waiting for the stuck client were replaced by newer ones: a queueing server skips
    // none. How many got through before its writes blocked depends on HTTP/2's flow-control
    // window, which gRPC grows with the measured bandwidth-delay product: 6-7 in optimised
    // builds, up to 13 in an unoptimised one (slower frames), so the bound is a quarter.
    CHECK(st.views[1].frames_skipped >= std::uint64_t(kFrames / 4));
    // Growth from the warm point (gRPC's pools, the allocator's arenas and the stuck client's
    // HTTP/2 receive window filled); a queue for the stuck client would add (kFrames - kWarm)
    // frames, 44 MB.
    const double grown_mb = (double(rss_end) - double(rss_warm)) / 1e6;
    MESSAGE("RSS growth after frame ", kWarm, ": ", grown_mb, " MB (a frame is ", kFrameMB, " MB)");
    // Reported, not checked: the process's RSS also holds both clients' receive buffers and what
    // the allocator keeps of freed frames, which varies by build (6-12 MB with g++, 27 MB with
    // clang, all of AddressSanitizer's quarantine), so it does not separate a queue (+44 MB)
    // from noise in every build. What bounds the server is the buffer count checked above.
    stuck.ctx.TryCancel();
  }

  TEST_CASE("a session log is read back, a torn last line is ignored and a bad one named") {
    const auto path = temp_path("bad.log");
    const std::string header =
        R"({"synmov_serve_log":1,"scene":"","scene_sha256":"x","seed":3,"first_frame":0,)"
        R"("end_frame":10,"options":{}})";
    {
      std::ofstream(path)
          << header << "\n"
          << R"({"seq":0,"frame":2,"camera":"c","pan":0.25,"tilt":null,"zoom":null})"
          << "\n"
          << R"({"produced":0,"views":{"c":["rgb"]}})"
          << "\n"
          << R"({"produced":1,"vi)";  // torn
    }
    const sv::SessionLog l = sv::read_session_log(path);
    CHECK(l.identity.seed == 3);
    REQUIRE(l.events.size() == 2);
    CHECK(std::get<sv::LoggedCamera>(l.events[0]).command.pan == 0.25);
    CHECK(!std::get<sv::LoggedCamera>(l.events[0]).command.tilt);
    CHECK(std::get<sv::LoggedFrame>(l.events[1]).views[0].second == sv::kServeRgb);
    {
      std::ofstream(path) << header << "\n"
                          << R"({"produced":11,"views":{}})"
                          << "\n";
    }
    CHECK_THROWS_WITH_AS(sv::read_session_log(path),
                         doctest::Contains("bad.log:2: field 'produced'"), synmov::Error);
    {
      std::ofstream(path) << header << "\n"
                          << R"({"produced":1,"views":{"c":["x"]}})"
                          << "\n";
    }
    CHECK_THROWS_WITH_AS(sv::read_session_log(path), doctest::Contains("unknown channel 'x'"),
                         synmov::Error);
  }
}
