// synmov serve under load (docs/serve.md, "Load"): the built-in museum with its people (texel
// 0.25 m, software renderer), every camera at --size (default 320x240), channels rgb, depth, ids.
// Per configuration (1, 4, 16 lockstep clients on one view; the same counts spread over four
// views) an in-process server on loopback serves --frames frames (default 20) to real gRPC
// clients, each on its own channel and thread, each acknowledging every frame at once:
//  - session frames per second (first frame received to last, all clients);
//  - latency: per client and frame, from the acknowledgement of the previous frame to the
//    arrival of this one (render + encode + transfer + waiting for the slowest client),
//    median and 95th percentile over all clients and frames;
// against the in-process cost of the same frames in the same run: the people stepped and
// World::render of every view watched, nothing encoded or sent: the ceiling of what any server
// could deliver. Ratio = served fps / in-process fps.
//
// Usage: serve_bench [--size WxH] [--frames N] [--threads T]
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "bench_harness.h"
#include "synmov/raster.h"
#include "synmov/serve.h"
#include "synmov_serve/v1/serve.grpc.pb.h"

namespace pb = synmov::serve::v1;
namespace sv = synmov::serve;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t0, Clock::time_point t1) {
  return std::chrono::duration<double, std::milli>(t1 - t0).count();
}

struct Result {
  double fps = 0, latency_median_ms = 0, latency_p95_ms = 0;
  int frames_each = 0;
};

Result run_session(const synmov::Scene& scene, const synmov::WorldOptions& wo, int width,
                   int height, int frames, int threads, int clients, int views) {
  synmov::World world(scene, wo);
  auto renderer = synmov::make_software_renderer();
  sv::ServeOptions o;
  o.listen = "127.0.0.1:0";
  o.end_frame = frames;
  o.width = width;
  o.height = height;
  o.threads = threads;
  o.wait_clients = clients;
  o.lockstep_timeout = 60;
  sv::Server server(world, *renderer, o, {"", "bench", scene.seed, "{}"});
  server.start();
  std::thread run([&] { server.run(); });
  const std::string address = "127.0.0.1:" + std::to_string(server.port());
  std::vector<std::vector<double>> lat(clients);
  std::vector<Clock::time_point> first(clients), last(clients);
  std::vector<int> count(clients, 0);
  std::vector<std::thread> ts;
  for (int i = 0; i < clients; ++i)
    ts.emplace_back([&, i] {
      grpc::ChannelArguments args;
      args.SetMaxReceiveMessageSize(-1);
      args.SetInt("grpc.use_local_subchannel_pool", 1);  // a connection of its own
      auto stub = pb::Cameras::NewStub(
          grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args));
      grpc::ClientContext ctx;
      pb::SubscribeRequest req;
      req.set_camera(scene.cameras[std::size_t(i % views)].id);
      for (pb::Channel c : {pb::RGB, pb::DEPTH, pb::IDS}) req.add_channels(c);
      auto reader = stub->Subscribe(&ctx, req);
      pb::ViewMessage m;
      if (!reader->Read(&m)) return;
      const std::uint64_t sub = m.subscribed().subscription();
      auto asked = Clock::now();
      while (reader->Read(&m)) {
        const auto now = Clock::now();
        if (count[i] == 0)
          first[i] = now;
        else
          lat[i].push_back(ms_since(asked, now));
        last[i] = now;
        ++count[i];
        grpc::ClientContext actx;
        pb::AckRequest a;
        a.set_subscription(sub);
        a.set_frame(m.frame().frame());
        pb::AckReply r;
        asked = Clock::now();
        if (!stub->Ack(&actx, a, &r).ok()) break;
      }
      reader->Finish();
    });
  for (auto& t : ts) t.join();
  run.join();
  Result res;
  std::vector<double> all;
  Clock::time_point t0 = first[0], t1 = last[0];
  for (int i = 0; i < clients; ++i) {
    all.insert(all.end(), lat[i].begin(), lat[i].end());
    t0 = std::min(t0, first[i]);
    t1 = std::max(t1, last[i]);
  }
  res.frames_each = *std::min_element(count.begin(), count.end());
  std::sort(all.begin(), all.end());
  if (!all.empty()) {
    res.latency_median_ms = all[all.size() / 2];
    res.latency_p95_ms = all[std::min(all.size() - 1, all.size() * 95 / 100)];
  }
  res.fps = (res.frames_each - 1) / std::max(1e-9, ms_since(t0, t1) / 1000.0);
  return res;
}

// The in-process ceiling: people stepped, every view rendered, for the same frames.
double in_process_fps(const synmov::Scene& scene, const synmov::WorldOptions& wo, int width,
                      int height, int frames, int threads, int views) {
  synmov::World world(scene, wo);
  auto renderer = synmov::make_software_renderer();
  synmov::RenderOptions ro;
  ro.channels = synmov::kChannelRgb | synmov::kChannelDepth | synmov::kChannelInstance;
  ro.threads = threads;
  world.people_at(0);
  const auto t0 = Clock::now();
  for (int f = 1; f < frames; ++f) {  // as the served fps: frames after the first
    const synmov::FrameContent c = world.people_at(f);
    for (int v = 0; v < views; ++v)
      (void)world.render(*renderer, c, scene.cameras[std::size_t(v)].resized(width, height), ro);
  }
  return (frames - 1) / (ms_since(t0, Clock::now()) / 1000.0);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int width = 320, height = 240, frames = 20, threads = 2;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--size" && i + 1 < argc) {
      std::sscanf(argv[++i], "%dx%d", &width, &height);
    } else if (a == "--frames" && i + 1 < argc) {
      frames = std::max(3, std::atoi(argv[++i]));
    } else if (a == "--threads" && i + 1 < argc) {
      threads = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: serve_bench [--size WxH] [--frames N] [--threads T]\n");
      return 2;
    }
  }
  const int runs = synmov::bench::runs_from_env(3);
  const synmov::Scene scene = synmov::builtin_museum();
  synmov::WorldOptions wo;
  wo.threads = threads;
  synmov::bench::print_header("synmov serve: lockstep clients against the in-process render");
  std::printf(
      "museum, %dx%d, rgb+depth+ids, %d frames, %d render threads, software backend, median of "
      "%d rounds\n",
      width, height, frames, threads, runs);
  std::printf("%-8s %-7s %12s %12s %8s %14s %11s\n", "views", "clients", "served fps",
              "in-proc fps", "ratio", "latency med ms", "p95 ms");
  for (int views : {1, 4}) {
    for (int clients : {1, 4, 16}) {
      if (views == 4 && clients == 1) continue;  // one client watches one view: row above
      // The views watched: client i watches view i % views.
      const int watched = std::min(clients, views);
      // Rounds alternate the two so that load drift on a shared machine hits both alike;
      // medians of SYNMOV_BENCH_RUNS (3) rounds.
      std::vector<double> bases, served, med, p95;
      Result r;
      for (int k = 0; k < runs; ++k) {
        bases.push_back(in_process_fps(scene, wo, width, height, frames, threads, watched));
        const Result one = run_session(scene, wo, width, height, frames, threads, clients, views);
        served.push_back(one.fps);
        med.push_back(one.latency_median_ms);
        p95.push_back(one.latency_p95_ms);
        r.frames_each = k == 0 ? one.frames_each : std::min(r.frames_each, one.frames_each);
      }
      const double base = median(bases);
      r.fps = median(served);
      r.latency_median_ms = median(med);
      r.latency_p95_ms = median(p95);
      std::printf("%-8d %-7d %12.2f %12.2f %8.2f %14.1f %11.1f%s\n", watched, clients, r.fps, base,
                  r.fps / base, r.latency_median_ms, r.latency_p95_ms,
                  r.frames_each == frames ? "" : "  (frames missing!)");
      std::fflush(stdout);
    }
  }
  return 0;
}
