// `synmov dataset`: a scene's frames and truth in the layouts the field's tools read: CDnet 2014
// (change detection), MOTChallenge (tracking) and COCO instances (segmentation), with the id
// map, world trajectories, calibrations and a manifest (docs/datasets.md).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "cli_args.h"
#include "commands.h"
#include "dataset_formats.h"
#include "dataset_shard.h"
#include "frame_job.h"
#include "output.h"
#include "synmov/lib.h"
#include "synmov/world.h"

namespace synmov::apps {

namespace fs = std::filesystem;

namespace {

constexpr const char* kUsage = R"(usage: synmov dataset [scene.json] [options]

Renders frames A .. B-1 of a scene (default: the built-in museum) from every requested camera
and writes them with their ground truth in the layouts the field's tools read. Dataset frame n
(1-based, as these formats count) is synmov frame A + n - 1. Under <out>:
  manifest.sha256               SHA-256 of every file (synmov verify <out>, sha256sum -c)
  ids.json                      instance id -> person: role (visitor, placed), group and member
                                or placement id, class (person)
  people.csv                    every person at every frame from 0 to B-1, placed people
                                included: frame,time,id,role,group,x,y,vx,vy,heading,anim
                                (x, y: the foot point on the floor, world metres, z = 0)
  objects.json                  static object id -> name
  calibrations/                 OpenCV FileStorage XML, WILDTRACK's layout
  <camera>/calibration.json     K, R, t, distortion (OpenCV conventions)
  <camera>/foot_points.csv      frame,id,u,v,in_image: each person's foot point in the image
                                (as cv2.projectPoints maps it), people in front of the camera
  <camera>/cdnet/               CDnet 2014: input/inNNNNNN.jpg, groundtruth/gtNNNNNN.png
                                (0 static, 50 shadow, 85 outside the ROI, 170 boundary band,
                                255 person), ROI.bmp, temporalROI.txt, background.png (the
                                same view with nobody in it)
  <camera>/mot/                 MOTChallenge: seqinfo.ini, img1/NNNNNN.jpg, gt/gt.txt (visible
                                box, visibility = visible / amodal pixels, class 1) and
                                gt/gt_amodal.txt (the whole silhouette's box, people wholly
                                hidden included)
  <camera>/coco/                COCO: images/NNNNNN.jpg, instances.json with visible and amodal
                                masks as compressed RLE

options:
  --format LIST       cdnet, mot, coco (comma-separated) or all (default all); mot and coco
                      render every person in view alone for the amodal truth (about one
                      ground-truth frame per person)
  --frames A:B        frames A .. B-1 (default 0:100); time of frame f is f / fps
  --cameras c1,c2     camera ids (default: all)
  --size WxH          render size; intrinsics are scaled to keep the field of view
  --image-format F    jpg (default, as CDnet and MOTChallenge ship) or png (lossless)
  --jpeg-quality Q    1..100 (default 95)
  --warmup N          CDnet: temporalROI.txt starts after the first N frames (default 0)
  --no-band           CDnet: no 170 band around people
  --roi X0,Y0,X1,Y1   CDnet: region of interest in pixels of the output size (default: all)
  --threads N         worker threads (default: hardware threads); output does not depend on it
  --backend NAME      software (default) or gl (OSMesa llvmpipe)
  --texel METRES      lightmap texel side (default 0.25); 0 = no bake
  --bake-cache DIR    where baked lightmaps are kept ("" = none)
  --no-cull           draw every room and every shadow volume (same pixels, slower)
  --out DIR           output folder (default ./dataset)
  --quiet             no progress bar
  --checkpoints DIR   a folder of exact crowd checkpoints of this scene (synmov simulate
                      --checkpoint-every S --out D writes D/checkpoints): the run starts from
                      the latest one at or before the first frame it needs instead of
                      simulating the crowd from frame 0; the same bytes either way. A damaged
                      checkpoint, or one of another scene, is an error naming the file
  --shard I/N         render only shard I (0-based) of N: items (frame, camera), frame-major,
                      split into N contiguous runs of sizes differing by at most one; each shard
                      writes its images under their final names and its parts of the shared
                      files under <out>/.shards/I-of-N/. Once all N have finished (any order,
                      any machines sharing <out>), `synmov dataset merge <out>` writes the same
                      files, byte for byte, as one process does (docs/scale-out.md)
Ctrl-C (SIGINT) or SIGTERM stops after the current image; every file written is complete, and
running the same command again renders only what is missing (exit status 128 + signal). A shard
that is rerun (preempted, requeued) likewise finds its finished images by their records and
renders only the rest.

usage: synmov dataset merge DIR   (synmov dataset merge --help)
)";

struct DatasetArgs {
  FrameJobArgs job = [] {
    FrameJobArgs j;
    j.last = 100;  // 4 s at 25 fps
    return j;
  }();
  bool cdnet = true, mot = true, coco = true;
  bool jpeg = true;
  int jpeg_quality = 95;
  int warmup = 0;
  bool band = true;
  fs::path out = "dataset";
  bool quiet = false;
  bool sharded = false;  ///< --shard given
  ShardId shard;
  fs::path checkpoints;  ///< --checkpoints; empty = simulate from frame 0
};

DatasetArgs parse_args(int argc, char** argv) {
  DatasetArgs a;
  ArgReader r(argc, argv);
  while (!r.done()) {
    bool opt = false;
    const std::string tok = r.next(opt);
    if (common_token(tok, opt, &a.job.scene_path) || parse_frame_job_option(tok, r, a.job)) {
      continue;
    } else if (tok == "--format") {
      a.cdnet = a.mot = a.coco = false;
      const std::vector<std::string> list = split_list(r.value(tok));
      if (list.empty()) throw UsageError("--format: empty list");
      for (const std::string& f : list) {
        if (f == "all")
          a.cdnet = a.mot = a.coco = true;
        else if (f == "cdnet")
          a.cdnet = true;
        else if (f == "mot")
          a.mot = true;
        else if (f == "coco")
          a.coco = true;
        else
          throw UsageError("--format: unknown format '" + f + "' (cdnet, mot, coco, all)");
      }
    } else if (tok == "--image-format") {
      const std::string v = r.value(tok);
      if (v != "jpg" && v != "png")
        throw UsageError("--image-format: expected jpg or png, got '" + v + "'");
      a.jpeg = v == "jpg";
    } else if (tok == "--jpeg-quality") {
      a.jpeg_quality = int(parse_int(tok, r.value(tok), 1, 100));
    } else if (tok == "--warmup") {
      a.warmup = int(parse_int(tok, r.value(tok), 0, 100000000));
    } else if (tok == "--no-band") {
      r.no_value(tok);
      a.band = false;
    } else if (tok == "--out") {
      a.out = r.value(tok);
      if (a.out.empty()) throw UsageError("--out: empty path");
    } else if (tok == "--quiet") {
      r.no_value(tok);
      a.quiet = true;
    } else if (tok == "--shard") {
      a.shard = parse_shard(r.value(tok));
      a.sharded = true;
    } else if (tok == "--checkpoints") {
      a.checkpoints = r.value(tok);
      if (a.checkpoints.empty()) throw UsageError("--checkpoints: empty path");
    } else {
      throw UsageError("unknown option '" + tok + "'");
    }
  }
  if (a.warmup >= a.job.last - a.job.first)
    throw UsageError("--warmup: " + std::to_string(a.warmup) + " frames leave none of the " +
                     std::to_string(a.job.last - a.job.first) + " to evaluate");
  return a;
}

std::string numbered(const char* prefix, int n, const char* ext) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%s%06d.%s", prefix, n, ext);
  return buf;
}

std::string fixed(double v, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

const char* role_name(PersonRole r) {
  return r == PersonRole::Visitor ? "visitor" : "placed";
}

// What ids.json says of one person, gathered from the frames as they are simulated.
struct IdentityRecord {
  PersonRole role = PersonRole::Visitor;
  int group = -1, placement = -1;
  int first_frame = 0, last_frame = 0;
};

// The visible mask of one id within its box.
Image<std::uint8_t> visible_mask(const Image<std::uint16_t>& ids, const IdBox& b) {
  Image<std::uint8_t> m(b.x1 - b.x0, b.y1 - b.y0, 1);
  for (int y = b.y0; y < b.y1; ++y)
    for (int x = b.x0; x < b.x1; ++x) m.at(x - b.x0, y - b.y0) = ids.at(x, y) == b.id ? 1 : 0;
  return m;
}

}  // namespace

void parse_dataset_options(int argc, char** argv) {
  if (argc >= 2 && std::string_view(argv[1]) == "merge")
    return parse_dataset_merge_options(argc - 1, argv + 1);
  (void)parse_args(argc, argv);
}

DatasetRange parse_dataset_range(int argc, char** argv) {
  const DatasetArgs a = parse_args(argc, argv);
  return {a.job.scene_path, a.job.first, a.job.last};
}

namespace {

// Restores `world` from the latest checkpoint in `dir` at or before `frame` and returns its
// frame; 0 (the world as it is, simulated from frame 0) when `dir` is empty or holds none. A
// checkpoint that is refused (damaged, another scene or version) is an error naming it and the
// way out: the run does not quietly fall back to hours of crowd simulation.
int restore_nearest_checkpoint(World& world, const fs::path& dir, int frame, bool quiet) {
  if (dir.empty() || frame <= 0) return 0;
  const std::optional<CheckpointFile> c = latest_checkpoint_at_or_before(dir, frame);
  if (!c) {
    if (!quiet)
      std::fprintf(stderr,
                   "synmov dataset: no checkpoint at or before frame %d in %s: simulating from "
                   "frame 0\n",
                   frame, dir.string().c_str());
    return 0;
  }
  try {
    const int k = world.restore_checkpoint(c->path);
    if (!quiet)
      std::fprintf(stderr, "synmov dataset: starting from %s (frame %d)\n", c->path.c_str(), k);
    return k;
  } catch (const Error& e) {
    throw Error(std::string("--checkpoints: ") + e.what() +
                "; write it again (synmov simulate ... --checkpoint-every), or remove it to "
                "start from an earlier one");
  }
}

// Everything that decides the bytes of the output, as one string: shards of one dataset must
// agree on it (threads, progress, bake cache and the folder's name do not change a byte).
std::string job_fingerprint(const DatasetArgs& a, const FrameJob& job) {
  std::string s = "synmov-dataset-v1";
  s += ";scene=" +
       (a.job.scene_path.empty() ? std::string("builtin-museum") : sha256_file(a.job.scene_path));
  s += ";frames=" + std::to_string(a.job.first) + ":" + std::to_string(a.job.last);
  for (const Camera& c : job.cameras)
    s += ";camera=" + c.id + "@" + std::to_string(c.width) + "x" + std::to_string(c.height);
  s += std::string(";formats=") + (a.cdnet ? "cdnet," : "") + (a.mot ? "mot," : "") +
       (a.coco ? "coco," : "");
  s += std::string(";image=") + (a.jpeg ? "jpg" : "png") + ":" + std::to_string(a.jpeg_quality);
  s += ";warmup=" + std::to_string(a.warmup) + ";band=" + (a.band ? "1" : "0");
  s += ";roi=" + std::to_string(a.job.roi[0]) + "," + std::to_string(a.job.roi[1]) + "," +
       std::to_string(a.job.roi[2]) + "," + std::to_string(a.job.roi[3]);
  char texel[32];
  std::snprintf(texel, sizeof texel, "%.17g", a.job.texel);
  s += std::string(";texel=") + texel + ";cull=" + (a.job.cull ? "1" : "0") +
       ";backend=" + a.job.backend;
  return s;
}

// The dataset's command-line words without --shard (a shard's record rebuilds any shard's
// command from them).
std::vector<std::string> args_without_shard(int argc, char** argv) {
  std::vector<std::string> out;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--shard") {
      ++i;
      continue;
    }
    if (a.rfind("--shard=", 0) == 0) continue;
    out.push_back(a);
  }
  return out;
}

nlohmann::json read_json_or_null(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) return nullptr;
  std::stringstream ss;
  ss << f.rdbuf();
  return nlohmann::json::parse(ss.str(), nullptr, /*allow_exceptions=*/false);
}

// True when every file a record lists is there with its hash.
bool files_intact(const OutputFolder& out, const nlohmann::json& files) {
  if (!files.is_object()) return false;
  for (const auto& [rel, hash] : files.items()) {
    const fs::path p = out.path(rel);
    if (!hash.is_string() || !fs::is_regular_file(p) || sha256_file(p) != hash.get<std::string>())
      return false;
  }
  return true;
}

}  // namespace

int run_dataset_command(int argc, char** argv) {
  if (argc >= 2 && std::string_view(argv[1]) == "merge")
    return run_dataset_merge_command(argc - 1, argv + 1);
  DatasetArgs args;
  if (const int rc = parse_command_line("dataset", kUsage, parse_args, argc, argv, args); rc >= 0)
    return rc;
  install_interrupt_handlers();
  // Without --shard: shard 0 of 1, then the merge.
  const ShardId shard = args.shard;
  const bool one_process = !args.sharded;

  // Every check of the input comes before the first file.
  FrameJob job = prepare_frame_job(args.job);
  const Scene& scene = job.scene;
  const std::vector<Camera>& cameras = job.cameras;
  const int threads = job.threads;
  std::unique_ptr<Renderer>& renderer = job.renderer;
  WorldOptions wo = job.world;
  World world(scene, wo);
  if (!world.visitor_groups_simulated())
    std::fprintf(stderr,
                 "synmov dataset: note: this synmov is built without crowd/: the scene's visitor "
                 "groups are not in it\n");

  const int length = args.job.last - args.job.first;
  WorkSplit split;
  split.first = args.job.first;
  split.frames = length;
  split.cameras = int(cameras.size());
  const long long item_begin = split.begin(shard), item_end = split.end(shard);
  // The crowd at the first frame this shard can need (its people's or its first item's; a
  // rerun may need a later one and steps on to it): from the latest checkpoint at or before
  // it, else frame 0. Either way the crowd's own checks, and a checkpoint's, come before any
  // output.
  if (std::error_code ec; !args.checkpoints.empty() && !fs::is_directory(args.checkpoints, ec))
    throw Error("--checkpoints " + args.checkpoints.string() +
                ": not a folder (synmov simulate --checkpoint-every S --out D writes "
                "D/checkpoints)");
  const int earliest =
      item_end > item_begin ? std::min(split.people_from(shard), split.frame_of(item_begin)) : 0;
  const int sim_from =
      earliest > 0 ? restore_nearest_checkpoint(world, args.checkpoints, earliest, args.quiet) : 0;
  if (sim_from == 0) world.people_at(0);
  if (interrupted()) return kExitInterruptedBase + interrupted();
  const std::string job_key = job_fingerprint(args, job);

  // Shards of another split in this folder would make the final merge refuse the folder:
  // said now, before any output (names sorted: directory order is the file system's).
  if (const fs::path shards = args.out / kShardsFolder; one_process && fs::is_directory(shards)) {
    std::vector<std::string> others;
    for (const auto& e : fs::directory_iterator(shards))
      if (e.path().filename() != shard_folder_name(shard))
        others.push_back(e.path().filename().string());
    std::sort(others.begin(), others.end());
    if (!others.empty()) {
      std::string list;
      for (const std::string& o : others) list += (list.empty() ? "" : ", ") + o;
      throw Error(shards.string() + ": holds shards of a sharded run (" + list +
                  "); finish and merge them (synmov dataset merge " +
                  shell_quote(args.out.string()) + ") or remove " + shards.string());
    }
  }
  OutputFolder out(args.out);
  const fs::path shard_rel = fs::path(kShardsFolder) / shard_folder_name(shard);
  const std::string shard_label =
      "shard " + std::to_string(shard.index) + "/" + std::to_string(shard.count);
  // A record of the same shard made with other options is not this shard's work.
  if (const nlohmann::json old = read_json_or_null(out.path(shard_rel / "shard.json"));
      !old.is_null() && (!old.is_object() || old.value("job", "") != job_key)) {
    if (!one_process)
      throw Error(out.path(shard_rel / "shard.json").string() +
                  ": this shard was started with other options (field 'job' differs); use the "
                  "same options for every shard, or remove " +
                  out.path(shard_rel).string());
    fs::remove_all(out.path(shard_rel));
  }
  const fs::path items_dir = out.folder(shard_rel / "items");
  // What an earlier, finished run of this shard recorded: its parts are trusted only while they
  // still hash as it said. The manifest goes now: it is written again when this run finishes.
  std::map<std::string, std::string> previous;
  if (const fs::path m = out.path(shard_rel / kManifestName); fs::is_regular_file(m)) {
    try {
      for (ManifestEntry& e : read_manifest(m)) previous[e.path] = e.sha256;
    } catch (const Error&) {
      previous.clear();  // unreadable: every part is checked against its own files only
    }
    fs::remove(m);
  }
  const auto part_intact = [&](const fs::path& rel) -> nlohmann::json {
    const fs::path p = out.path(rel);
    if (!fs::is_regular_file(p)) return nullptr;
    const auto it = previous.find(rel.generic_string());
    if (it != previous.end() && sha256_file(p) != it->second) return nullptr;
    nlohmann::json j = read_json_or_null(p);
    return j.is_object() ? j : nlohmann::json(nullptr);
  };
  {
    std::error_code ec;
    fs::path program = fs::read_symlink("/proc/self/exe", ec);
    if (ec) program = "synmov";
    nlohmann::json rec;
    rec["format"] = "synmov-dataset-shard";
    rec["version"] = 1;
    rec["shard"] = shard.index;
    rec["count"] = shard.count;
    rec["program"] = program.string();
    rec["cwd"] = fs::current_path().string();
    rec["args"] = args_without_shard(argc, argv);
    rec["job"] = job_key;
    rec["items"] = {item_begin, item_end};
    nlohmann::json cams = nlohmann::json::array();
    for (const Camera& c : cameras) cams.push_back(c.id);
    rec["layout"] = {{"scene", scene.name}, {"cameras", cams},   {"cdnet", args.cdnet},
                     {"mot", args.mot},     {"coco", args.coco}, {"first", args.job.first},
                     {"frames", length}};
    write_file_atomic(out.path(shard_rel / "shard.json"), rec.dump(2) + "\n");
  }

  int stale = out.remove_stale_temporaries(items_dir);
  stale += out.remove_stale_temporaries(out.path(shard_rel));
  const char* image_ext = args.jpeg ? "jpg" : "png";
  // Files this shard writes under their final names, with their hashes, per record.
  nlohmann::json record_files = nlohmann::json::object();
  const auto final_file = [&](const fs::path& rel) {
    const fs::path p = out.file(rel);
    record_files[rel.generic_string()] = "";  // hashed once written (seal below)
    return p;
  };
  const auto seal = [&]() {
    for (auto& [rel, hash] : record_files.items()) hash = sha256_file(out.path(rel));
    nlohmann::json files = std::move(record_files);
    record_files = nlohmann::json::object();
    return files;
  };
  const auto write_image = [&](const fs::path& rel, const Image<std::uint8_t>& img) {
    if (args.jpeg)
      write_jpeg(final_file(rel), img, args.jpeg_quality);
    else
      write_png(final_file(rel), img);
  };
  // The folders, also for shards that write nothing there: a merge of shards that own no image
  // of a format still finds the folders one process makes.
  for (const Camera& c : cameras) {
    const fs::path cd = c.id;
    for (const char* sub :
         {"cdnet/input", "cdnet/groundtruth", "mot/img1", "mot/gt", "coco/images"}) {
      const std::string s = sub;
      if ((s.rfind("cdnet", 0) == 0 && !args.cdnet) || (s.rfind("mot", 0) == 0 && !args.mot) ||
          (s.rfind("coco", 0) == 0 && !args.coco))
        continue;
      // Temporaries in folders shards share are removed by one process only: a shard cannot
      // tell another machine's live temporary from a dead one (the merge removes the rest).
      const fs::path dir = out.folder(cd / sub);
      if (one_process) stale += out.remove_stale_temporaries(dir);
    }
    if (one_process) stale += out.remove_stale_temporaries(out.folder(cd));
  }
  if (one_process) stale += out.remove_stale_temporaries(out.path("."));

  // The files written once, by the owner of item 0.
  if (split.owns_statics(shard)) {
    const fs::path rel = shard_rel / "statics.json";
    const nlohmann::json old = part_intact(rel);
    if (old.is_null() || !files_intact(out, old.value("files", nlohmann::json()))) {
      nlohmann::json objects = nlohmann::json::object();
      for (const auto& [id, name] : world.statics().object_names)
        objects[std::to_string(id)] = name;
      write_file_atomic(final_file("objects.json"), objects.dump(2) + "\n");
      for (const Camera& c : cameras) {
        const fs::path cd = c.id;
        if (args.cdnet) {
          if (one_process) stale += out.remove_stale_temporaries(out.folder(cd / "cdnet"));
          Image<std::uint8_t> roi(c.width, c.height, 1, 255);
          if (args.job.roi[2] > 0)
            for (int y = 0; y < c.height; ++y)
              for (int x = 0; x < c.width; ++x)
                if (x < args.job.roi[0] || x >= args.job.roi[2] || y < args.job.roi[1] ||
                    y >= args.job.roi[3])
                  roi.at(x, y) = 0;
          write_bmp(final_file(cd / "cdnet" / "ROI.bmp"), roi);
          write_file_atomic(final_file(cd / "cdnet" / "temporalROI.txt"),
                            std::to_string(args.warmup + 1) + " " + std::to_string(length) + "\n");
          // The empty background: the static scene of the first frame, nobody in it.
          FrameContent empty;
          empty.frame = args.job.first;
          empty.time = args.job.first / scene.fps;
          RenderOptions bg;
          bg.channels = kChannelRgb;
          bg.threads = threads;
          write_png(final_file(cd / "cdnet" / "background.png"),
                    world.render(*renderer, empty, c, bg).rgb);
        }
        if (args.mot) {
          if (one_process) stale += out.remove_stale_temporaries(out.folder(cd / "mot"));
          write_file_atomic(final_file(cd / "mot" / "seqinfo.ini"),
                            mot_seqinfo(scene.name + "-" + c.id, scene.fps, length, c.width,
                                        c.height, std::string(".") + image_ext, args.job.first));
        }
      }
      const std::size_t before = out.written().size();
      stale += write_camera_calibrations(out, cameras);
      for (std::size_t i = before; i < out.written().size(); ++i)
        record_files[out.written()[i]] = "";
      nlohmann::json rec;
      rec["files"] = seal();
      write_file_atomic(out.path(rel), rec.dump(1) + "\n");
    }
  }
  if (stale > 0 && !args.quiet)
    std::fprintf(stderr, "synmov dataset: removed %d temporaries left by an earlier, killed run\n",
                 stale);

  // What is left to do: items without an intact record, and the people part.
  const auto item_rel = [&](long long item) {
    char name[48];
    std::snprintf(name, sizeof name, "%06d-%03d.json", split.frame_of(item) - split.first + 1,
                  split.camera_of(item));
    return shard_rel / "items" / name;
  };
  std::vector<char> todo(std::size_t(item_end - item_begin), 0);
  // Up to last_needed: the last frame this run poses.
  int missing = 0, last_needed = -1;
  for (long long item = item_begin; item < item_end; ++item) {
    const nlohmann::json rec = part_intact(item_rel(item));
    if (!rec.is_null() && files_intact(out, rec.value("files", nlohmann::json()))) continue;
    todo[std::size_t(item - item_begin)] = 1;
    ++missing;
    last_needed = std::max(last_needed, split.frame_of(item));
  }
  const int people_from = split.people_from(shard), people_to = split.people_to(shard);
  const fs::path people_rel = shard_rel / "people.json";
  bool need_people = true;
  if (const nlohmann::json p = part_intact(people_rel);
      !p.is_null() && p.value("from", -1) == people_from && p.value("to", -1) == people_to)
    need_people = false;
  if (need_people && people_to > people_from) last_needed = std::max(last_needed, people_to - 1);

  RenderOptions opts;
  opts.channels = kChannelRgb | kChannelInstance | kChannelLabels;
  opts.threads = threads;
  opts.label_boundary_band = args.band;
  opts.roi_rect = args.job.roi;
  const bool amodal = args.mot || args.coco;

  std::map<std::uint32_t, IdentityRecord> identities;
  std::string people_csv;
  Progress progress(!args.quiet);
  int done = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = sim_from; f <= last_needed; ++f) {
    if (interrupted()) break;
    const bool people_frame = need_people && f >= people_from && f < people_to;
    // This frame's items of this shard (items of one frame are consecutive).
    long long lo = std::max(item_begin, (long long)(f - split.first) * split.cameras);
    long long hi = std::min(item_end, (long long)(f - split.first + 1) * split.cameras);
    if (f < split.first) lo = hi = 0;
    bool render_frame = false;
    for (long long item = lo; item < hi; ++item)
      render_frame |= todo[std::size_t(item - item_begin)];
    if (!people_frame && !render_frame) {
      // A frame nobody needs is stepped, not posed, except once a second of scene time: so a
      // long run-up shows progress and notices a signal (exact either way: posing reads the
      // crowd, the N = 1 run poses every frame).
      if (f % std::max(1, int(scene.fps)) == 0) {
        world.people_at(f);
        progress.update("simulating to frame " + std::to_string(last_needed), f, last_needed,
                        "frames");
      }
      continue;
    }
    const FrameContent content = world.people_at(f);
    if (people_frame) {
      for (const PersonState& p : content.people) {
        auto [it, fresh] = identities.try_emplace(p.id);
        if (fresh) {
          it->second.role = p.role;
          it->second.group = p.group;
          it->second.placement = p.placement;
          it->second.first_frame = f;
        }
        it->second.last_frame = f;
        people_csv += std::to_string(f) + ',' + fixed(content.time, 6) + ',' +
                      std::to_string(p.id) + ',' + role_name(p.role) + ',' +
                      (p.group >= 0 ? scene.groups[std::size_t(p.group)].id : std::string()) + ',' +
                      fixed(p.position.x, 6) + ',' + fixed(p.position.y, 6) + ',' +
                      fixed(p.velocity.x, 6) + ',' + fixed(p.velocity.y, 6) + ',' +
                      fixed(p.heading, 6) + ',' + p.anim + '\n';
      }
    }
    if (f < args.job.first) {
      if (f % std::max(1, int(scene.fps)) == 0)
        progress.update("simulating to frame " + std::to_string(args.job.first), f, args.job.first,
                        "frames");
      continue;
    }
    const int n = f - args.job.first + 1;  // dataset frame number
    for (long long item = lo; item < hi; ++item) {
      if (interrupted()) break;
      if (!todo[std::size_t(item - item_begin)]) continue;
      const std::size_t k = std::size_t(split.camera_of(item));
      const Camera& c = cameras[k];
      const fs::path cd = c.id;
      std::string foot, mot_gt, mot_amodal;
      nlohmann::json coco_image, coco_annotations = nlohmann::json::array();
      for (const PersonState& p : content.people) {
        const glm::dvec3 foot_point(p.position, 0.0);
        if (c.to_camera(foot_point).z <= c.near) continue;
        const glm::dvec2 uv = c.project(foot_point);
        const bool inside =
            uv.x >= -0.5 && uv.y >= -0.5 && uv.x < c.width - 0.5 && uv.y < c.height - 0.5;
        foot += std::to_string(n) + ',' + std::to_string(p.id) + ',' + fixed(uv.x, 3) + ',' +
                fixed(uv.y, 3) + ',' + (inside ? "1" : "0") + '\n';
      }
      const FrameBuffers fb = world.render(*renderer, content, c, opts);
      if (args.cdnet) {
        write_image(cd / "cdnet" / "input" / numbered("in", n, image_ext), fb.rgb);
        write_png(final_file(cd / "cdnet" / "groundtruth" / numbered("gt", n, "png")), fb.labels);
      }
      if (args.mot) write_image(cd / "mot" / "img1" / numbered("", n, image_ext), fb.rgb);
      if (args.coco) {
        const std::string name = numbered("", n, image_ext);
        write_image(cd / "coco" / "images" / name, fb.rgb);
        coco_image = {{"id", n},           {"file_name", "images/" + name},
                      {"width", c.width},  {"height", c.height},
                      {"synmov_frame", f}, {"time", content.time}};
      }
      if (amodal) {
        const std::vector<IdBox> boxes = visible_boxes(fb.instance);
        const std::vector<AmodalMask> masks = world.amodal_masks(*renderer, content, c, threads);
        std::size_t b = 0;
        for (const AmodalMask& m : masks) {
          while (b < boxes.size() && boxes[b].id < m.id) ++b;
          const IdBox* vis = b < boxes.size() && boxes[b].id == m.id ? &boxes[b] : nullptr;
          // A person is never visible beyond their silhouette; visibility is in [0, 1].
          const std::uint64_t visible = vis ? std::uint64_t(vis->pixels) : 0;
          const double visibility = std::min(1.0, double(visible) / double(m.pixels));
          const auto [bx0, by0, bx1, by1] = m.box;
          if (args.mot) {
            if (vis)
              mot_gt += mot_row(n, m.id, vis->x0 + 1, vis->y0 + 1, vis->x1 - vis->x0,
                                vis->y1 - vis->y0, visibility);
            // In the visible box's terms: its left is the 1-based index of its leftmost pixel,
            // whose left edge lies at that index - 1.5 (pixel centres at 0-based integers), and
            // its width counts pixels, edge to edge. The amodal box's edges go the same way.
            mot_amodal += mot_row(n, m.id, bx0 + 1.5, by0 + 1.5, bx1 - bx0, by1 - by0, visibility);
          }
          if (args.coco && vis) {
            // The annotation's "id" counts over the whole dataset: the merge gives it.
            nlohmann::json a;
            a["image_id"] = n;
            a["category_id"] = 1;
            a["iscrowd"] = 0;
            a["person_id"] = m.id;
            a["segmentation"] = {{"size", {c.height, c.width}},
                                 {"counts", coco_rle(visible_mask(fb.instance, *vis), vis->x0,
                                                     vis->y0, c.width, c.height)}};
            a["area"] = visible;
            a["bbox"] = {vis->x0, vis->y0, vis->x1 - vis->x0, vis->y1 - vis->y0};
            a["visibility"] = visibility;
            a["amodal_segmentation"] = {
                {"size", {c.height, c.width}},
                {"counts", coco_rle(m.mask, m.x0, m.y0, c.width, c.height)}};
            a["amodal_area"] = m.pixels;
            a["amodal_bbox"] = {m.x0, m.y0, m.mask.width, m.mask.height};
            coco_annotations.push_back(std::move(a));
          }
        }
      }
      // The item's record, after its files: its presence says they are whole.
      nlohmann::json rec;
      rec["frame"] = f;
      rec["n"] = n;
      rec["camera"] = c.id;
      rec["foot"] = foot;
      rec["mot_gt"] = mot_gt;
      rec["mot_amodal"] = mot_amodal;
      if (args.coco) rec["coco_image"] = coco_image;
      rec["coco_annotations"] = std::move(coco_annotations);
      rec["files"] = seal();
      write_file_atomic(out.path(item_rel(item)), rec.dump() + "\n");
      ++done;
      progress.update("synmov dataset", done, missing, "images", done == missing);
    }
  }
  progress.finish();
  if (interrupted()) {
    std::fprintf(stderr,
                 "synmov dataset: interrupted by signal %d after %d of %d images; every file "
                 "written is complete; the same command renders only what is missing\n",
                 interrupted(), done, missing);
    return kExitInterruptedBase + interrupted();
  }
  if (need_people) {
    nlohmann::json ids = nlohmann::json::array();
    for (const auto& [id, r] : identities)
      ids.push_back(
          {{"id", id},
           {"role", role_name(r.role)},
           {"group", r.group},
           {"group_id", r.group >= 0 ? scene.groups[std::size_t(r.group)].id : ""},
           {"placement_id", r.placement >= 0 ? scene.people[std::size_t(r.placement)].id : ""},
           {"first", r.first_frame},
           {"last", r.last_frame}});
    nlohmann::json rec;
    rec["from"] = people_from;
    rec["to"] = people_to;
    rec["rows"] = people_csv;
    rec["identities"] = std::move(ids);
    write_file_atomic(out.path(people_rel), rec.dump() + "\n");
  }
  // The shard's manifest, last: its parts and the final files they list, relative to <out>.
  {
    std::map<std::string, std::string> entries;
    const auto add_part = [&](const fs::path& rel, bool with_files) {
      entries[rel.generic_string()] = sha256_file(out.path(rel));
      if (!with_files) return;
      const nlohmann::json j = read_json_or_null(out.path(rel));
      for (const auto& [file, hash] : j.at("files").items())
        entries[file] = hash.get<std::string>();
    };
    if (split.owns_statics(shard)) add_part(shard_rel / "statics.json", true);
    for (long long item = item_begin; item < item_end; ++item) add_part(item_rel(item), true);
    add_part(people_rel, false);
    std::string text;
    for (const auto& [path, hash] : entries) text += hash + "  " + path + "\n";
    write_file_atomic(out.path(shard_rel / kManifestName), text);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const long long owned = item_end - item_begin;
  if (one_process) {
    merge_dataset_shards(args.out);
    if (!args.quiet)
      std::printf("synmov dataset: %d frames x %zu cameras in %.2f s (%.1f images/s) -> %s\n",
                  length, cameras.size(), seconds, done / std::max(seconds, 1e-9),
                  args.out.string().c_str());
  } else if (!args.quiet) {
    std::printf(
        "synmov dataset: %s: %lld images (%d rendered now, %lld found finished) in %.2f s -> %s; "
        "when every shard is done: synmov dataset merge %s\n",
        shard_label.c_str(), owned, done, owned - done, seconds, args.out.string().c_str(),
        shell_quote(args.out.string()).c_str());
  }
  return 0;
}

}  // namespace synmov::apps
