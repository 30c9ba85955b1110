// The shard split rule, the shards' records and `synmov dataset merge` (dataset_shard.h).
#include "dataset_shard.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "cli_args.h"
#include "output.h"
#include "synmov/lib.h"

namespace synmov::apps {

namespace fs = std::filesystem;

ShardId parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos)
    throw UsageError("--shard: expected I/N (0 <= I < N), got '" + text + "'");
  ShardId s;
  s.count = int(parse_int("--shard (N of I/N)", text.substr(slash + 1), 1, kMaxShards));
  s.index = int(parse_int("--shard (I of I/N)", text.substr(0, slash), 0, s.count - 1));
  return s;
}

std::string shard_folder_name(ShardId s) {
  return std::to_string(s.index) + "-of-" + std::to_string(s.count);
}

namespace {
long long ceil_div(long long a, long long b) {
  return (a + b - 1) / b;
}
}  // namespace

int WorkSplit::people_from(ShardId s) const {
  if (owns_statics(s)) return 0;  // the frames before `first` too
  return first + int(ceil_div(begin(s), cameras));
}

int WorkSplit::people_to(ShardId s) const {
  return first + int(ceil_div(end(s), cameras));
}

std::string shell_quote(const std::string& w) {
  const bool plain = !w.empty() && std::all_of(w.begin(), w.end(), [](char c) {
    return std::isalnum((unsigned char)c) ||
           std::string_view("-_./:=,+@%").find(c) != std::string_view::npos;
  });
  if (plain) return w;
  std::string q = "'";
  for (const char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string shard_command(const std::string& cwd, const std::string& program,
                          const std::vector<std::string>& args, ShardId s) {
  std::string c = "cd " + shell_quote(cwd) + " && " + shell_quote(program) + " dataset";
  for (const std::string& a : args) c += " " + shell_quote(a);
  return c + " --shard " + std::to_string(s.index) + "/" + std::to_string(s.count);
}

namespace {

nlohmann::json read_json(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw Error(p.string() + ": cannot open");
  std::stringstream ss;
  ss << f.rdbuf();
  try {
    return nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::exception& e) {
    throw Error(p.string() + ": not valid JSON: " + e.what());
  }
}

// A field of a shard record, with the file and field named when it is missing or of another
// type (a record from another version, or edited).
template <class T>
T field(const nlohmann::json& j, const char* name, const fs::path& file) {
  if (!j.is_object() || !j.contains(name))
    throw Error(file.string() + ": field '" + name + "' is missing");
  try {
    return j.at(name).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw Error(file.string() + ": field '" + name + "' has the wrong type");
  }
}

struct Identity {
  std::string role, group_id, placement_id;
  int group = -1, first = 0, last = 0;
};

constexpr const char* kMergeUsage = R"(usage: synmov dataset merge DIR [options]

Joins the shards of a dataset (synmov dataset ... --shard I/N --out DIR, any order of finishing)
into the files one process writes: ids.json, people.csv, each camera's foot_points.csv, MOT's
gt/gt.txt and gt_amodal.txt, COCO's instances.json, and manifest.sha256 over every file. Every
file a shard lists in DIR/.shards/I-of-N/manifest.sha256 is checked against its hash first; a
missing, unfinished or damaged shard is named with the command that redoes it, and nothing is
written. On success DIR/.shards is removed. Exit status 0, 1 on an incomplete or damaged shard.

options:
  --quiet   no summary line
)";

struct MergeArgs {
  std::string dir;
  bool quiet = false;
};

MergeArgs parse_merge_args(int argc, char** argv) {
  MergeArgs a;
  ArgReader r(argc, argv);
  while (!r.done()) {
    bool opt = false;
    const std::string tok = r.next(opt);
    if (common_token(tok, opt, &a.dir)) {
      continue;
    } else if (tok == "--quiet") {
      r.no_value(tok);
      a.quiet = true;
    } else {
      throw UsageError("unknown option '" + tok + "'");
    }
  }
  if (a.dir.empty()) throw UsageError("give the dataset folder (the shards' --out)");
  return a;
}

}  // namespace

MergeResult merge_dataset_shards(const fs::path& out) {
  const fs::path root = out / kShardsFolder;
  if (!fs::is_directory(root))
    throw Error(root.string() + ": no shards here (written by synmov dataset ... --shard I/N)");
  // Every shard folder, by count then index.
  const std::regex name_re("([0-9]{1,7})-of-([0-9]{1,7})");
  std::map<int, std::set<int>> by_count;
  for (const auto& e : fs::directory_iterator(root)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (!e.is_directory() || !std::regex_match(name, m, name_re)) continue;
    by_count[std::stoi(m[2].str())].insert(std::stoi(m[1].str()));
  }
  if (by_count.empty()) throw Error(root.string() + ": no shard folders (<I>-of-<N>)");
  if (by_count.size() > 1) {
    std::string counts;
    for (const auto& [n, _] : by_count) counts += (counts.empty() ? "" : ", ") + std::to_string(n);
    throw Error(root.string() + ": shards of different splits (N = " + counts +
                "); keep the folders of one split and remove the others");
  }
  const int count = by_count.begin()->first;

  // The reference record: the first readable shard.json; every other must describe the same job.
  nlohmann::json ref;
  fs::path ref_file;
  for (int i = 0; i < count && ref.is_null(); ++i) {
    const fs::path p = root / shard_folder_name({i, count}) / "shard.json";
    if (!fs::is_regular_file(p)) continue;
    try {
      nlohmann::json j = read_json(p);
      if (field<int>(j, "version", p) == 1 && field<int>(j, "count", p) == count) {
        ref = std::move(j);
        ref_file = p;
      }
    } catch (const Error&) {
      // A damaged record is reported with its shard below.
    }
  }
  if (ref.is_null())
    throw Error(root.string() + ": no readable shard.json in any of the " + std::to_string(count) +
                " shards; rerun them");
  const std::string job = field<std::string>(ref, "job", ref_file);
  const std::string cwd = field<std::string>(ref, "cwd", ref_file);
  const std::string program = field<std::string>(ref, "program", ref_file);
  const auto args = field<std::vector<std::string>>(ref, "args", ref_file);
  const nlohmann::json layout = field<nlohmann::json>(ref, "layout", ref_file);
  WorkSplit split;
  split.first = field<int>(layout, "first", ref_file);
  split.frames = field<int>(layout, "frames", ref_file);
  const auto camera_ids = field<std::vector<std::string>>(layout, "cameras", ref_file);
  split.cameras = int(camera_ids.size());
  // CDnet has no accumulated file: its images and statics are in the shards' manifests.
  (void)field<bool>(layout, "cdnet", ref_file);
  const bool mot = field<bool>(layout, "mot", ref_file);
  const bool coco = field<bool>(layout, "coco", ref_file);
  const std::string scene_name = field<std::string>(layout, "scene", ref_file);
  if (split.cameras < 1 || split.frames < 1) throw Error(ref_file.string() + ": empty layout");

  // Check every shard against its own manifest before reading any part.
  std::vector<std::string> problems;
  // Outside .shards, from every shard's manifest, each just checked against its file.
  std::vector<ManifestEntry> final_files;
  for (int i = 0; i < count; ++i) {
    const ShardId s{i, count};
    const std::string rel = std::string(kShardsFolder) + "/" + shard_folder_name(s);
    const fs::path dir = out / rel;
    std::string why;
    if (!fs::is_regular_file(dir / "shard.json")) {
      why = "never started (no " + rel + "/shard.json)";
    } else if (!fs::is_regular_file(dir / kManifestName)) {
      why = "not finished (no " + rel + "/" + kManifestName + ")";
    } else {
      try {
        const nlohmann::json j = read_json(dir / "shard.json");
        if (field<std::string>(j, "job", dir / "shard.json") != job)
          why = "made with other options than shard " + ref_file.parent_path().filename().string();
        std::vector<std::string> bad;
        for (const ManifestEntry& e : read_manifest(dir / kManifestName)) {
          const fs::path p = out / e.path;
          if (!fs::is_regular_file(p))
            bad.push_back("missing " + e.path);
          else if (sha256_file(p) != e.sha256)
            bad.push_back("damaged " + e.path);
          else if (e.path.rfind(std::string(kShardsFolder) + "/", 0) != 0)
            final_files.push_back(e);
        }
        if (!bad.empty() && why.empty()) {
          why = bad.front();
          if (bad.size() > 1) why += " and " + std::to_string(bad.size() - 1) + " more files";
        }
      } catch (const Error& e) {
        why = e.what();
      }
    }
    if (!why.empty())
      problems.push_back("  shard " + std::to_string(i) + "/" + std::to_string(count) + ": " + why +
                         "\n    redo: " + shard_command(cwd, program, args, s));
  }
  if (!problems.empty()) {
    std::string msg = out.string() + ": " + std::to_string(problems.size()) + " of " +
                      std::to_string(count) + " shards are not complete; nothing merged:";
    for (const std::string& p : problems) msg += "\n" + p;
    msg += "\nthen run: synmov dataset merge " + shell_quote(out.string());
    throw Error(msg);
  }

  // Assemble in the one process's order: shards in index order hold contiguous, increasing
  // item ranges and people frames (WorkSplit), so concatenation is that order.
  struct CameraText {
    std::string foot, mot_gt, mot_amodal;
    nlohmann::json coco_images = nlohmann::json::array();
    nlohmann::json coco_annotations = nlohmann::json::array();
  };
  std::vector<CameraText> cams(camera_ids.size());
  std::string people_csv = "frame,time,id,role,group,x,y,vx,vy,heading,anim\n";
  std::map<std::uint32_t, Identity> identities;
  long long annotation_id = 0;
  for (int i = 0; i < count; ++i) {
    const ShardId s{i, count};
    const fs::path dir = root / shard_folder_name(s);
    const fs::path people_file = dir / "people.json";
    const nlohmann::json people = read_json(people_file);
    people_csv += field<std::string>(people, "rows", people_file);
    for (const nlohmann::json& r : field<nlohmann::json>(people, "identities", people_file)) {
      const auto id = field<std::uint32_t>(r, "id", people_file);
      Identity v;
      v.role = field<std::string>(r, "role", people_file);
      v.group = field<int>(r, "group", people_file);
      v.group_id = field<std::string>(r, "group_id", people_file);
      v.placement_id = field<std::string>(r, "placement_id", people_file);
      v.first = field<int>(r, "first", people_file);
      v.last = field<int>(r, "last", people_file);
      auto [it, fresh] = identities.try_emplace(id, v);
      if (!fresh) {
        Identity& w = it->second;
        if (w.role != v.role || w.group != v.group || w.placement_id != v.placement_id)
          throw Error(people_file.string() + ": person " + std::to_string(id) +
                      " differs from an earlier shard's (the shards simulated different crowds)");
        w.first = std::min(w.first, v.first);
        w.last = std::max(w.last, v.last);
      }
    }
    for (long long item = split.begin(s); item < split.end(s); ++item) {
      const int k = split.camera_of(item);
      const int n = split.frame_of(item) - split.first + 1;
      char name[48];
      std::snprintf(name, sizeof name, "%06d-%03d.json", n, k);
      const fs::path item_file = dir / "items" / name;
      const nlohmann::json it = read_json(item_file);
      CameraText& c = cams[std::size_t(k)];
      c.foot += field<std::string>(it, "foot", item_file);
      if (mot) {
        c.mot_gt += field<std::string>(it, "mot_gt", item_file);
        c.mot_amodal += field<std::string>(it, "mot_amodal", item_file);
      }
      if (coco) {
        c.coco_images.push_back(field<nlohmann::json>(it, "coco_image", item_file));
        for (nlohmann::json a : field<nlohmann::json>(it, "coco_annotations", item_file)) {
          // Annotation ids count over the whole dataset, frame-major as rendered.
          a["id"] = ++annotation_id;
          c.coco_annotations.push_back(std::move(a));
        }
      }
    }
  }

  OutputFolder folder(out);
  // ids.json: visitors' member index is their rank among their group's ids (ids are given in
  // the order people enter).
  std::map<int, std::vector<std::uint32_t>> members;
  for (const auto& [id, r] : identities)
    if (r.role == "visitor") members[r.group].push_back(id);
  nlohmann::json ids = nlohmann::json::object();
  for (const auto& [id, r] : identities) {
    nlohmann::json j;
    j["role"] = r.role;
    j["class"] = "person";
    if (r.role == "visitor") {
      const auto& m = members[r.group];
      j["group"] = r.group_id;
      j["member"] = int(std::find(m.begin(), m.end(), id) - m.begin());
      j["leader"] = "invisible (the group's leader is not drawn)";
    } else {
      j["placement"] = r.placement_id;
      j["leader"] = "none";
    }
    j["first_frame"] = r.first;
    j["last_frame"] = r.last;
    ids[std::to_string(id)] = j;
  }
  std::vector<std::string> written;
  const auto put = [&](const fs::path& rel, const std::string& text) {
    write_file_atomic(folder.file(rel), text);
    written.push_back(rel.generic_string());
  };
  put("ids.json", ids.dump(2) + "\n");
  put("people.csv", people_csv);
  for (std::size_t k = 0; k < camera_ids.size(); ++k) {
    const fs::path cd = camera_ids[k];
    CameraText& c = cams[k];
    put(cd / "foot_points.csv", "frame,id,u,v,in_image\n" + c.foot);
    if (mot) {
      put(cd / "mot" / "gt" / "gt.txt", c.mot_gt);
      put(cd / "mot" / "gt" / "gt_amodal.txt", c.mot_amodal);
    }
    if (coco) {
      nlohmann::json j;
      j["info"] = {{"description", "synmov " + scene_name + " camera " + camera_ids[k]},
                   {"version", "1"}};
      j["categories"] = {{{"id", 1}, {"name", "person"}, {"supercategory", "person"}}};
      j["images"] = std::move(c.coco_images);
      j["annotations"] = std::move(c.coco_annotations);
      put(cd / "coco" / "instances.json", j.dump() + "\n");
    }
  }
  write_manifest(out, final_files, written);
  fs::remove_all(root);
  MergeResult r;
  r.shards = count;
  r.files = final_files.size() + written.size();
  return r;
}

void parse_dataset_merge_options(int argc, char** argv) {
  (void)parse_merge_args(argc, argv);
}

int run_dataset_merge_command(int argc, char** argv) {
  MergeArgs args;
  if (const int rc =
          parse_command_line("dataset merge", kMergeUsage, parse_merge_args, argc, argv, args);
      rc >= 0)
    return rc;
  const MergeResult r = merge_dataset_shards(args.dir);
  if (!args.quiet)
    std::printf("synmov dataset merge: %d shards -> %s (%zu files in %s)\n", r.shards,
                args.dir.c_str(), r.files, kManifestName);
  return 0;
}

}  // namespace synmov::apps
