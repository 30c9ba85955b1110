// synmov_golden: golden-image checks of the two render backends (docs/golden.md).
//
//   synmov_golden refs --backend software|gl [--regenerate]   hashes (and museum PNGs) against
//                                                             golden/refs; compare by default
//   synmov_golden cross                                       software vs GL, pixel by pixel
//   synmov_golden repro --backend software|gl                 thread counts / processes agree
//   synmov_golden cull [--backend software|gl]                culled == unculled museum frames
//   synmov_golden hashes --backend software|gl [--threads N]  print hashes (child processes)
//   synmov_golden dump --backend software|gl --out DIR         PNGs of rgb and ids to look at
//   synmov_golden selftest --out DIR                           the checks themselves can fail
// Common options: --only SUBSTRING (scene filter), --refs DIR, --report FILE (JSON report),
// --museum-size WxH. Regeneration happens only with --regenerate or SYNMOV_GOLDEN_REGENERATE=1.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "compare.h"
#include "scenes.h"
#include "synmov/lib.h"
#include "tolerance.h"
#ifdef SYNMOV_GOLDEN_HAVE_RASTER
#include "synmov/raster.h"
#endif
#ifdef SYNMOV_GOLDEN_HAVE_GL
#include "synmov/gl_backend.h"
#endif

namespace fs = std::filesystem;
using nlohmann::json;
using synmov::FrameBuffers;
using synmov::golden::GoldenScene;

namespace {

struct Options {
  std::string command;
  std::string backend;
  bool regenerate = false;
  std::string only;
  fs::path refs = SYNMOV_GOLDEN_REFS_DIR;
  fs::path report;
  fs::path out;
  int threads = 1;
  int museum_w = 256, museum_h = 192;
};

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "synmov_golden: " << why
            << "\nusage: synmov_golden refs|cross|repro|hashes [--backend software|gl] "
               "[--regenerate] [--only NAME] [--refs DIR] [--report FILE] [--threads N] "
               "[--museum-size WxH]\n";
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  if (argc < 2) usage("no command");
  o.command = argv[1];
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--backend")
      o.backend = value();
    else if (a == "--regenerate")
      o.regenerate = true;
    else if (a == "--only")
      o.only = value();
    else if (a == "--refs")
      o.refs = value();
    else if (a == "--report")
      o.report = value();
    else if (a == "--out")
      o.out = value();
    else if (a == "--threads")
      o.threads = std::atoi(value().c_str());
    else if (a == "--museum-size") {
      const std::string v = value();
      if (std::sscanf(v.c_str(), "%dx%d", &o.museum_w, &o.museum_h) != 2 || o.museum_w <= 0 ||
          o.museum_h <= 0)
        usage("bad --museum-size " + v);
    } else
      usage("unknown argument " + a);
  }
  // The variable regenerates the references of `refs` runs (e.g. under ctest) and is ignored
  // by the other commands, which have nothing to regenerate.
  if (const char* e = std::getenv("SYNMOV_GOLDEN_REGENERATE");
      e && std::string(e) == "1" && o.command == "refs")
    o.regenerate = true;
  if (o.regenerate && o.command != "refs") usage("--regenerate only applies to 'refs'");
  if (o.threads < 1) usage("--threads must be >= 1");
  return o;
}

bool have_backend(const std::string& name) {
#ifdef SYNMOV_GOLDEN_HAVE_RASTER
  if (name == "software") return true;
#endif
#ifdef SYNMOV_GOLDEN_HAVE_GL
  if (name == "gl") return true;
#endif
  return false;
}

std::unique_ptr<synmov::Renderer> make_backend(const std::string& name) {
#ifdef SYNMOV_GOLDEN_HAVE_RASTER
  if (name == "software") return synmov::make_software_renderer();
#endif
#ifdef SYNMOV_GOLDEN_HAVE_GL
  if (name == "gl") return synmov::make_gl_renderer();
#endif
  throw synmov::Error("golden: backend '" + name + "' is not built in this configuration");
}

std::string implementation(const std::string& backend, const synmov::Renderer& r) {
#ifdef SYNMOV_GOLDEN_HAVE_GL
  if (backend == "gl") return synmov::gl_renderer_description(r);
#endif
  return std::string(r.name());
}

std::vector<std::unique_ptr<GoldenScene>> scenes(const Options& o) {
  std::vector<std::unique_ptr<GoldenScene>> all = synmov::golden::targeted_scenes();
  for (auto& m : synmov::golden::museum_scenes(o.museum_w, o.museum_h)) all.push_back(std::move(m));
  // The people scenes cost a crowd simulation: made only when the filter can keep one.
  bool people_wanted = o.only.empty();
  for (const std::string& n : synmov::golden::museum_people_names())
    people_wanted = people_wanted || n.find(o.only) != std::string::npos;
  if (people_wanted)
    for (auto& m : synmov::golden::museum_people_scenes(o.museum_w, o.museum_h))
      all.push_back(std::move(m));
  std::vector<std::unique_ptr<GoldenScene>> kept;
  for (auto& s : all)
    if (o.only.empty() || s->name.find(o.only) != std::string::npos) kept.push_back(std::move(s));
  if (kept.empty()) throw synmov::Error("golden: no scene matches --only '" + o.only + "'");
  return kept;
}

FrameBuffers render(synmov::Renderer& r, const GoldenScene& s, int threads) {
  const synmov::ChannelMask ch =
      synmov::golden::kAllChannels | (s.shadows ? synmov::golden::kShadowChannels : 0u);
  return r.render(s.list, {ch, threads});
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw synmov::Error("golden: cannot read " + p.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Scenes whose RGB reference is also kept as a PNG to look at (golden/refs/museum/): the museum
// and the light scenes, the ones a person checks by eye.
bool has_png_reference(const GoldenScene& s) {
  return s.name.rfind("museum_", 0) == 0 || s.name.rfind("light_", 0) == 0;
}

// ---- refs: hashes against the stored references ------------------------------------------

int cmd_refs(const Options& o, json& report) {
  if (!have_backend(o.backend)) usage("refs needs --backend software|gl (built: see docs)");
  auto renderer = make_backend(o.backend);
  const std::string impl = implementation(o.backend, *renderer);
  int failures = 0;
  for (const auto& s : scenes(o)) {
    const FrameBuffers fb = render(*renderer, *s, o.threads);
    const auto hashes = synmov::golden::channel_hashes(fb);
    const fs::path ref = o.refs / (s->name + "." + o.backend + ".json");
    const fs::path png = o.refs / "museum" / (s->name + "." + o.backend + ".png");
    json entry{{"scene", s->name}, {"backend", o.backend}};
    if (o.regenerate) {
      json j{{"scene", s->name},
             {"description", s->description},
             {"backend", o.backend},
             {"implementation", impl},
             {"width", s->list.width},
             {"height", s->list.height},
             {"triangles", s->list.indices.size() / 3},
             {"sha256", hashes},
             {"generated_by", "synmov_golden refs --backend " + o.backend + " --regenerate"}};
      fs::create_directories(o.refs);
      synmov::write_file_atomic(ref, j.dump(2) + "\n");
      if (has_png_reference(*s)) {
        fs::create_directories(png.parent_path());
        synmov::write_png(png, fb.rgb);
      }
      std::printf("[refs %s] %-20s regenerated %s\n", o.backend.c_str(), s->name.c_str(),
                  ref.filename().c_str());
      entry["result"] = "regenerated";
      report["refs"].push_back(entry);
      continue;
    }
    if (!fs::exists(ref)) {
      std::printf(
          "[refs %s] %-20s FAIL: no reference %s (run: synmov_golden refs --backend %s "
          "--regenerate)\n",
          o.backend.c_str(), s->name.c_str(), ref.c_str(), o.backend.c_str());
      ++failures;
      entry["result"] = "missing reference";
      report["refs"].push_back(entry);
      continue;
    }
    const json j = json::parse(read_text(ref));
    std::string bad;
    for (const auto& [ch, h] : hashes) {
      const std::string want = j["sha256"].value(ch, std::string("<none>"));
      if (want != h) bad += " " + ch;
    }
    if (has_png_reference(*s) && fs::exists(png)) {
      const auto diff = synmov::golden::diff_rgb(synmov::read_image8(png), fb.rgb);
      if (diff.differing != 0) bad += " museum-png(" + std::to_string(diff.differing) + " px)";
    }
    const std::string recorded = j.value("implementation", std::string());
    if (bad.empty()) {
      std::printf("[refs %s] %-20s PASS\n", o.backend.c_str(), s->name.c_str());
      entry["result"] = "pass";
    } else {
      ++failures;
      std::printf("[refs %s] %-20s FAIL: hash differs for%s%s\n", o.backend.c_str(),
                  s->name.c_str(), bad.c_str(),
                  recorded != impl
                      ? (" (reference made with '" + recorded + "', now '" + impl + "')").c_str()
                      : "");
      entry["result"] = "fail";
      entry["differs"] = bad;
    }
    report["refs"].push_back(entry);
  }
  return failures;
}

// ---- cross: software against GL ------------------------------------------------------------

json diff_json(const synmov::golden::ChannelDiff& d) {
  json j{{"differing_pixels", d.differing},
         {"pixels", d.pixels},
         {"max_abs_diff", d.max_abs},
         {"over_1", d.over_1}};
  if (d.channel == "rgb") j["psnr_db"] = std::isfinite(d.psnr_db) ? json(d.psnr_db) : json("inf");
  if (d.channel == "depth") j["coverage_mismatch"] = d.coverage_mismatch;
  if (d.first_x >= 0)
    j["first"] = {{"x", d.first_x}, {"y", d.first_y}, {"software", d.first_a}, {"gl", d.first_b}};
  return j;
}

int check_channel_subsets(synmov::Renderer& sw, synmov::Renderer& gl, const GoldenScene& s,
                          json& report);

int cmd_cross(const Options& o, json& report) {
  if (!have_backend("software") || !have_backend("gl")) {
    std::printf("[cross] SKIP: needs both the software and the GL backend in this build\n");
    return 0;
  }
  auto sw = make_backend("software");
  auto gl = make_backend("gl");
  std::printf("[cross] software '%s' vs '%s'\n", std::string(sw->name()).c_str(),
              implementation("gl", *gl).c_str());
  int failures = 0;
  for (const auto& s : scenes(o)) {
    const FrameBuffers a = render(*sw, *s, o.threads);
    const FrameBuffers b = render(*gl, *s, 1);
    using namespace synmov::golden;
    const ChannelDiff inst = diff_u16("instance", a.instance, b.instance);
    const ChannelDiff obj = diff_u16("object", a.object, b.object);
    const ChannelDiff wd = diff_window_depth(a.window_depth, b.window_depth);
    const ChannelDiff dep = diff_depth(a.depth, b.depth);
    const ChannelDiff rgb = diff_rgb(a.rgb, b.rgb);
    // Shadow channels are exact: both backends rasterize the same volume triangles.
    const ChannelDiff smask = diff_u16("shadow", a.shadow, b.shadow);
    const ChannelDiff sid = diff_u16("shadow_instance", a.shadow_instance, b.shadow_instance);
    const bool labels_differ = a.labels.pixels != b.labels.pixels;
    const RgbTolerance& tol = rgb_tolerance(s->name);
    const double px = double(rgb.pixels);
    std::vector<std::string> why;
    if (inst.differing) why.push_back("instance ids differ");
    if (obj.differing) why.push_back("object ids differ");
    if (wd.differing) why.push_back("window depth differs");
    if (smask.differing) why.push_back("shadow masks differ");
    if (sid.differing) why.push_back("shadow instance ids differ");
    if (labels_differ) why.push_back("labels differ");
    if (dep.coverage_mismatch) why.push_back("depth coverage differs");
    if (dep.max_abs > kMaxDepthRelativeError) why.push_back("metric depth error");
    if (rgb.max_abs > tol.max_abs_diff) why.push_back("rgb max abs diff");
    if (rgb.differing > tol.max_share_differing * px) why.push_back("rgb share differing");
    if (rgb.over_1 > tol.max_share_over_1 * px) why.push_back("rgb share over 1");
    std::printf(
        "[cross] %-20s ids %lld/%lld px, wdepth %lld px (max %.0f), depth rel %.2g, rgb %lld px "
        "(%.3f%%, >1: %lld) max %.0f PSNR %.1f dB -> %s\n",
        s->name.c_str(), inst.differing, obj.differing, wd.differing, wd.max_abs, dep.max_abs,
        rgb.differing, 100.0 * rgb.differing / px, rgb.over_1, rgb.max_abs, rgb.psnr_db,
        why.empty() ? "PASS" : "FAIL");
    if (s->shadows)
      std::printf("        shadow mask %lld px, shadow ids %lld px, labels %s\n", smask.differing,
                  sid.differing, labels_differ ? "differ" : "identical");
    for (const ChannelDiff* d : {&inst, &obj, &wd, &smask, &sid})
      if (d->differing)
        std::printf("        first %s difference at (%d, %d): software %.0f, gl %.0f\n",
                    d->channel.c_str(), d->first_x, d->first_y, d->first_a, d->first_b);
    json e{{"scene", s->name},
           {"instance", diff_json(inst)},
           {"object", diff_json(obj)},
           {"window_depth", diff_json(wd)},
           {"depth", diff_json(dep)},
           {"rgb", diff_json(rgb)},
           {"rgb_tolerance",
            {{"max_abs_diff", tol.max_abs_diff},
             {"max_share_differing", tol.max_share_differing},
             {"max_share_over_1", tol.max_share_over_1}}},
           {"result", why.empty() ? "pass" : "fail"}};
    if (!why.empty()) {
      ++failures;
      e["why"] = why;
    }
    report["cross"].push_back(e);
  }
  // Channel subsets on the first scene with a texture (else the first scene).
  const auto all = scenes(o);
  const GoldenScene* subset_scene = all.front().get();
  for (const auto& s : all)
    if (s->list.textures && !s->list.textures->empty()) {
      subset_scene = s.get();
      break;
    }
  failures += check_channel_subsets(*sw, *gl, *subset_scene, report);
  return failures;
}

// Every channel subset on one scene: each backend fills exactly the requested buffers, with
// the same contents as in its all-channel render (so a caller asking for less gets the same
// pixels).
int check_channel_subsets(synmov::Renderer& sw, synmov::Renderer& gl, const GoldenScene& s,
                          json& report) {
  int failures = 0;
  const auto full_sw = synmov::golden::channel_hashes(render(sw, s, 1));
  const auto full_gl = synmov::golden::channel_hashes(render(gl, s, 1));
  for (synmov::ChannelMask mask = 1; mask <= synmov::golden::kAllChannels; ++mask) {
    std::map<std::string, std::string> want_sw, want_gl;
    auto want = [&](const char* ch, bool on) {
      if (on) {
        want_sw[ch] = full_sw.at(ch);
        want_gl[ch] = full_gl.at(ch);
      }
    };
    want("rgb", mask & synmov::kChannelRgb);
    want("depth", mask & synmov::kChannelDepth);
    want("window_depth", mask & synmov::kChannelDepth);
    want("instance", mask & synmov::kChannelInstance);
    want("object", mask & synmov::kChannelObject);
    const bool ok = synmov::golden::channel_hashes(sw.render(s.list, {mask, 1})) == want_sw &&
                    synmov::golden::channel_hashes(gl.render(s.list, {mask, 1})) == want_gl;
    if (!ok) {
      ++failures;
      std::printf("[cross] channel mask %u on %s: buffers differ from the full render\n", mask,
                  s.name.c_str());
    }
  }
  std::printf("[cross] %-20s channel subsets 1..15: %s\n", s.name.c_str(),
              failures ? "FAIL" : "PASS (only requested buffers, same contents)");
  report["channel_subsets"] = {{"scene", s.name}, {"failures", failures}};
  return failures;
}

// ---- repro: thread counts and processes ----------------------------------------------------

std::map<std::string, std::string> all_hashes(synmov::Renderer& r, const Options& o, int threads) {
  std::map<std::string, std::string> h;
  for (const auto& s : scenes(o))
    for (const auto& [ch, v] : synmov::golden::channel_hashes(render(r, *s, threads)))
      h[s->name + " " + ch] = v;
  return h;
}

int cmd_hashes(const Options& o) {
  if (!have_backend(o.backend)) usage("hashes needs --backend software|gl");
  auto r = make_backend(o.backend);
  for (const auto& [k, v] : all_hashes(*r, o, o.threads))
    std::printf("%s %s\n", k.c_str(), v.c_str());
  return 0;
}

int cmd_dump(const Options& o) {
  if (!have_backend(o.backend) || o.out.empty()) usage("dump needs --backend and --out DIR");
  auto r = make_backend(o.backend);
  fs::create_directories(o.out);
  for (const auto& s : scenes(o)) {
    const FrameBuffers fb = render(*r, *s, o.threads);
    const std::string base = (o.out / (s->name + "." + o.backend)).string();
    synmov::write_png(base + ".rgb.png", fb.rgb);
    synmov::write_png(base + ".object.png", synmov::colourise_ids(fb.object));
    synmov::write_png(base + ".instance.png", synmov::colourise_ids(fb.instance));
    if (s->shadows) {
      synmov::write_png(base + ".shadow_instance.png", synmov::colourise_ids(fb.shadow_instance));
      synmov::write_png(base + ".labels.png", fb.labels);
      long long shadowed = 0;
      for (std::uint16_t m : fb.shadow.pixels) shadowed += m != 0;
      const auto& st = s->shadows->stats;
      std::printf(
          "[dump] %s: %lld shadowed px, %d volumes drawn, %lld volume triangles, camera "
          "in the shadow of lights mask %u\n",
          s->name.c_str(), shadowed, st.volumes_drawn, (long long)st.volume_triangles,
          unsigned(synmov::ray_cast_shadow(*s->shadows, s->camera.centre())));
    }
  }
  return 0;
}

// The harness checks its own failure paths, so that a golden check that "passes" means
// something: a changed hash, a missing reference and a differing pixel must each be reported.
int cmd_selftest(const Options& o) {
  if (o.out.empty()) usage("selftest needs --out DIR (a scratch folder)");
  int bad = 0;
  auto expect = [&](bool ok, const char* what) {
    std::printf("[selftest] %-58s %s\n", what, ok ? "PASS" : "FAIL");
    bad += !ok;
  };
  using namespace synmov::golden;
  // Pixel comparisons on images with known differences.
  synmov::Image<std::uint8_t> a(4, 3, 3, 100), b = a;
  b.at(1, 2, 0) = 103;
  b.at(3, 0, 2) = 99;
  const ChannelDiff d = diff_rgb(a, b);
  expect(d.differing == 2 && d.over_1 == 1 && d.max_abs == 3 && d.first_x == 3 && d.first_y == 0,
         "diff_rgb counts, max and first pixel");
  const double mse = (9.0 + 1.0) / 36.0;
  expect(std::abs(d.psnr_db - 10.0 * std::log10(255.0 * 255.0 / mse)) < 1e-9, "diff_rgb PSNR");
  expect(std::isinf(diff_rgb(a, a).psnr_db) && diff_rgb(a, a).differing == 0,
         "identical images: 0 pixels, PSNR inf");
  synmov::Image<float> da(2, 2, 1, 2.0f), db = da;
  db.at(0, 1) = 2.0f * (1.0f + 1e-4f);
  db.at(1, 1) = std::numeric_limits<float>::infinity();
  const ChannelDiff dd = diff_depth(da, db);
  expect(dd.coverage_mismatch == 1 && dd.max_abs > 0.9e-4 && dd.max_abs < 1.1e-4,
         "diff_depth relative error and coverage mismatch");
  bool threw = false;
  try {
    diff_rgb(a, synmov::Image<std::uint8_t>(4, 4, 3));
  } catch (const synmov::Error&) {
    threw = true;
  }
  expect(threw, "different sizes throw");
  // Reference round trip with the first available backend on the first scene.
  Options r = o;
  r.command = "refs";
  r.backend = have_backend("software") ? "software" : "gl";
  r.refs = o.out / "refs";
  r.only = "shared_edges";
  std::filesystem::remove_all(r.refs);
  json scratch;
  r.regenerate = true;
  expect(cmd_refs(r, scratch) == 0, "regenerate writes a reference");
  r.regenerate = false;
  expect(cmd_refs(r, scratch) == 0, "compare passes against it");
  const fs::path ref = r.refs / ("shared_edges." + r.backend + ".json");
  json j = json::parse(read_text(ref));
  std::string h = j["sha256"]["object"];
  h[0] = h[0] == '0' ? '1' : '0';
  j["sha256"]["object"] = h;
  synmov::write_file_atomic(ref, j.dump(2));
  expect(cmd_refs(r, scratch) == 1, "a changed object hash fails");
  fs::remove(ref);
  expect(cmd_refs(r, scratch) == 1, "a missing reference fails");
  std::printf("synmov_golden selftest: %d failure(s)\n", bad);
  return bad == 0 ? 0 : 1;
}

std::string self_exe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw synmov::Error("golden: cannot find its own executable (/proc/self/exe)");
  return p.string();
}

// Runs this program as `env hashes --backend gl` in a child process and parses its output.
std::map<std::string, std::string> child_hashes(const Options& o, const std::string& env) {
  std::string cmd = env + " '" + self_exe() + "' hashes --backend " + o.backend;
  if (!o.only.empty()) cmd += " --only '" + o.only + "'";
  cmd += " --museum-size " + std::to_string(o.museum_w) + "x" + std::to_string(o.museum_h);
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) throw synmov::Error("golden: cannot run " + cmd);
  std::map<std::string, std::string> h;
  char line[512];
  while (std::fgets(line, sizeof line, p)) {
    std::string s(line);
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    const auto sp = s.rfind(' ');
    if (sp != std::string::npos) h[s.substr(0, sp)] = s.substr(sp + 1);
  }
  if (pclose(p) != 0) throw synmov::Error("golden: child failed: " + cmd);
  return h;
}

int compare_hash_sets(const std::string& label, const std::map<std::string, std::string>& base,
                      const std::map<std::string, std::string>& other, json& report) {
  int bad = 0;
  for (const auto& [k, v] : base) {
    const auto it = other.find(k);
    if (it == other.end() || it->second != v) {
      ++bad;
      std::printf("[repro] %s: %s differs\n", label.c_str(), k.c_str());
    }
  }
  if (other.size() != base.size()) ++bad;
  std::printf("[repro] %-40s %zu hashes %s\n", label.c_str(), base.size(),
              bad ? "FAIL" : "PASS (identical)");
  report["repro"].push_back({{"check", label}, {"hashes", base.size()}, {"differing", bad}});
  return bad ? 1 : 0;
}

// Culled against unculled (docs/lighting.md, culling): the museum with its people from every
// camera at several frames, rendered by one backend with WorldOptions::cull on and off; every
// channel's hash must be equal, and the report says what culling skipped.
int cmd_cull(const Options& o, json& report) {
  const std::string backend = o.backend.empty() ? "software" : o.backend;
  if (!have_backend(backend)) usage("cull needs a built backend");
  auto r = make_backend(backend);
  synmov::WorldOptions on, off;
  off.cull = false;
  synmov::World culled(synmov::builtin_museum(), on), unculled(synmov::builtin_museum(), off);
  synmov::RenderOptions ro;
  ro.channels = synmov::kAllChannels;
  ro.threads = o.threads;
  int failures = 0;
  for (int frame : synmov::golden::cull_check_frames()) {
    const synmov::FrameContent a = culled.people_at(frame), b = unculled.people_at(frame);
    for (const synmov::Camera& full : culled.scene().cameras) {
      if (!o.only.empty() && full.id.find(o.only) == std::string::npos) continue;
      const synmov::Camera cam = full.resized(o.museum_w, o.museum_h);
      synmov::DrawList la = culled.draw_list(a, cam), lb = unculled.draw_list(b, cam);
      const synmov::ShadowVolumes va = culled.shadow_volumes(a, la, cam),
                                  vb = unculled.shadow_volumes(b, lb, cam);
      la.shadows = &va;
      lb.shadows = &vb;
      const auto ha = synmov::golden::channel_hashes(r->render(la, ro));
      const auto hb = synmov::golden::channel_hashes(r->render(lb, ro));
      std::vector<std::string> differ;
      for (const auto& [k, v] : hb)
        if (ha.count(k) == 0 || ha.at(k) != v) differ.push_back(k);
      if (ha.size() != hb.size()) differ.push_back("(channel set)");
      const auto rooms = culled.visible_rooms(cam);
      int n_rooms = 0;
      for (auto v : rooms) n_rooms += v;
      std::printf(
          "[cull] frame %5d %-16s rooms %d/%zu triangles %7zu/%7zu volume tris %7lld/%7lld %s\n",
          frame, cam.id.c_str(), n_rooms, rooms.size(), la.indices.size() / 3,
          lb.indices.size() / 3, (long long)va.stats.volume_triangles,
          (long long)vb.stats.volume_triangles, differ.empty() ? "PASS" : "FAIL");
      for (const std::string& k : differ) std::printf("[cull]   channel %s differs\n", k.c_str());
      failures += differ.empty() ? 0 : 1;
      report["cull"].push_back({{"frame", frame},
                                {"camera", cam.id},
                                {"rooms_visible", n_rooms},
                                {"triangles_culled", la.indices.size() / 3},
                                {"triangles_unculled", lb.indices.size() / 3},
                                {"volume_triangles_culled", va.stats.volume_triangles},
                                {"volume_triangles_unculled", vb.stats.volume_triangles},
                                {"differing_channels", differ}});
    }
  }
  return failures;
}

int cmd_repro(const Options& o, json& report) {
  if (!have_backend(o.backend)) usage("repro needs --backend software|gl");
  auto r = make_backend(o.backend);
  const auto base = all_hashes(*r, o, 1);
  int failures = 0;
  if (o.backend == "software") {
    for (int t : {2, 8})
      failures += compare_hash_sets("software threads 1 vs " + std::to_string(t), base,
                                    all_hashes(*r, o, t), report);
  } else {
    failures +=
        compare_hash_sets("gl same process, second render", base, all_hashes(*r, o, 1), report);
    // Thread counts (0 = rasterize on the calling thread) and a 128-bit (SSE) JIT instead of
    // the host's 256-bit AVX2 one: identical hashes show the GL output depends on neither, so
    // the GL references should hold on other x86-64 hosts with the same Mesa.
    for (const char* env :
         {"LP_NUM_THREADS=1", "LP_NUM_THREADS=3", "LP_NUM_THREADS=0", "LP_NATIVE_VECTOR_WIDTH=128"})
      failures += compare_hash_sets(std::string("gl child process ") + env, base,
                                    child_hashes(o, env), report);
  }
  return failures;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    json report{{"command", o.command}, {"backend", o.backend}};
    int failures = 0;
    if (o.command == "refs")
      failures = cmd_refs(o, report);
    else if (o.command == "cross")
      failures = cmd_cross(o, report);
    else if (o.command == "repro")
      failures = cmd_repro(o, report);
    else if (o.command == "cull")
      failures = cmd_cull(o, report);
    else if (o.command == "hashes")
      return cmd_hashes(o);
    else if (o.command == "dump")
      return cmd_dump(o);
    else if (o.command == "selftest")
      return cmd_selftest(o);
    else
      usage("unknown command " + o.command);
    report["failures"] = failures;
    if (!o.report.empty()) synmov::write_file_atomic(o.report, report.dump(2) + "\n");
    std::printf("synmov_golden %s: %d failure(s)\n", o.command.c_str(), failures);
    return failures == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "synmov_golden: %s\n", e.what());
    return 1;
  }
}
