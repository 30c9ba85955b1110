// `synmov slurm SPEC`: the sbatch scripts of one sharded dataset (docs/scale-out.md): a simulate
// job that runs the sequence's crowd once and writes exact checkpoints, a job array of render
// shards (`synmov dataset ... --shard $SLURM_ARRAY_TASK_ID/N --checkpoints ...`) that starts
// once it succeeded, and a merge job that runs after every task succeeded (each step
// --dependency=afterok on the one before). The scripts are plain shell; Slurm is only what
// starts them.
#include <sys/wait.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli_args.h"
#include "commands.h"
#include "dataset_shard.h"
#include "synmov/lib.h"

namespace synmov::apps {

namespace fs = std::filesystem;

namespace {

constexpr const char* kUsage = R"(usage: synmov slurm SPEC.json [options]

Prints the sbatch scripts of one plan for a sharded `synmov dataset` (docs/scale-out.md):
  simulate.sbatch synmov simulate ... --checkpoint-every S --out OUT.simulate: the crowd of the
                  sequence, once, with exact checkpoints (docs/checkpoints.md)
  render.sbatch   a job array of N tasks, task I running synmov dataset ... --shard I/N
                  --checkpoints OUT.simulate/checkpoints (it starts from the latest checkpoint
                  before its first frame; requeue-safe: a rerun renders only what is missing),
                  submitted with --dependency=afterok:<simulate job>
  merge.sbatch    synmov dataset merge OUT, submitted with --dependency=afterok:<array job>
  submit.sh       the sbatch calls that chain them
Without checkpoints (checkpoint_every 0, or a sequence shorter than one interval) there is no
simulate job: each task simulates the crowd from frame 0 to its first frame (the same bytes).
SPEC is a JSON object (every field optional except "out"):
  "out"           dataset folder, shared by every node (relative: to the current folder)
  "scene"         scene file (default: the built-in museum)
  "frames"        "A:B" (default "0:100")
  "cameras"       list of camera ids (default: all)
  "size"          "WxH"
  "format"        "all" (default), or a list as for --format: "cdnet,mot"
  "image_format"  "jpg" (default) or "png"
  "dataset_args"  more `synmov dataset` options, as a list of words
  "shards"        N, array tasks (default 4)
  "synmov"        the program on the nodes (default: this program's path)
  "job_name"      (default "synmov")
  "partition"     Slurm partition (default: the cluster's default)
  "logs"          folder of the jobs' logs (default: OUT + ".slurm")
  "checkpoint_every"  seconds of scene time between checkpoints (default 10; 0 = no simulate
                  job)
  "simulate"      {"cpus": 1, "mem": "1G", "time": "02:00:00"}: the simulate job (defaults)
  "render"        {"cpus": 2, "mem": "2G", "time": "02:00:00"}: per array task (defaults)
  "merge"         {"cpus": 1, "mem": "1G", "time": "00:30:00"} (defaults)
The defaults come from bench/shard/shard_bench.sh (docs/scale-out.md): a task renders about 2.5
museum images (640x480, every format) per second per core and peaks at about 250 MB; the
simulate job runs the museum's crowd 120 to 160 times faster than real time with a checkpoint
every 10 s (about 70 KiB each), peaking near 250 MB.

options:
  --out DIR        write the scripts into DIR instead of printing them
  --submit         submit them (sbatch --parsable) and print the job ids; the scripts go to
                   --out DIR, or to the logs folder
  --sbatch PROG    the sbatch to run (default: sbatch on PATH)
)";

// The shortest decimal that reads back as v (std::to_chars), for numbers on command lines.
std::string format_double(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

struct Resources {
  int cpus = 1;
  std::string mem, time;
};

struct SlurmArgs {
  std::string spec;
  std::string out;
  bool submit = false;
  std::string sbatch = "sbatch";
};

SlurmArgs parse_args(int argc, char** argv) {
  SlurmArgs a;
  ArgReader r(argc, argv);
  while (!r.done()) {
    bool opt = false;
    const std::string tok = r.next(opt);
    if (common_token(tok, opt, &a.spec)) {
      continue;
    } else if (tok == "--out") {
      a.out = r.value(tok);
      if (a.out.empty()) throw UsageError("--out: empty path");
    } else if (tok == "--submit") {
      r.no_value(tok);
      a.submit = true;
    } else if (tok == "--sbatch") {
      a.sbatch = r.value(tok);
      if (a.sbatch.empty()) throw UsageError("--sbatch: empty program");
    } else {
      throw UsageError("unknown option '" + tok + "'");
    }
  }
  if (a.spec.empty()) throw UsageError("give the plan's SPEC.json");
  return a;
}

// The plan the spec describes, every field checked.
struct Plan {
  std::vector<std::string> dataset_args;  ///< without --threads, --quiet, --out, --shard
  std::string out, program, job_name = "synmov", partition, logs;
  int shards = 4;
  double checkpoint_every = 10;  ///< seconds of scene time; 0 = no simulate job
  /// The simulate job: `synmov simulate [scene] --duration` (seconds, frames 0 .. last - 1), the
  /// scene the dataset options name ("" = the built-in museum);
  /// none (empty simulate_out) when no checkpoint falls in that span.
  std::string scene, simulate_out;
  double duration = 0;
  Resources simulate{1, "1G", "02:00:00"}, render{2, "2G", "02:00:00"}, merge{1, "1G", "00:30:00"};
};

class SpecReader {
 public:
  explicit SpecReader(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw Error(file_ + ": field '" + field + "': " + what);
  }
  std::string string(const nlohmann::json& j, const std::string& field) const {
    if (!j.is_string() || j.get<std::string>().empty()) fail(field, "expected a non-empty string");
    return j.get<std::string>();
  }
  int integer(const nlohmann::json& j, const std::string& field, int lo, int hi) const {
    if (!j.is_number_integer() || j.get<long long>() < lo || j.get<long long>() > hi)
      fail(field,
           "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return j.get<int>();
  }
  Resources resources(const nlohmann::json& j, const std::string& field, Resources r) const {
    if (!j.is_object()) fail(field, "expected an object {\"cpus\", \"mem\", \"time\"}");
    for (const auto& [k, v] : j.items()) {
      const std::string f = field + "." + k;
      if (k == "cpus") {
        r.cpus = integer(v, f, 1, 4096);
      } else if (k == "mem") {
        r.mem = string(v, f);
        if (!std::regex_match(r.mem, std::regex("[0-9]+[KMGT]?")))
          fail(f, "expected Slurm's memory size, e.g. 2G or 500M, got '" + r.mem + "'");
      } else if (k == "time") {
        r.time = string(v, f);
        if (!std::regex_match(r.time, std::regex("([0-9]+-)?[0-9]{1,2}:[0-9]{2}:[0-9]{2}|[0-9]+")))
          fail(f, "expected Slurm's time limit, [D-]HH:MM:SS or minutes, got '" + r.time + "'");
      } else {
        fail(f, "unknown field (cpus, mem, time)");
      }
    }
    return r;
  }

 private:
  std::string file_;
};

Plan read_plan(const std::string& file) {
  std::ifstream f(file, std::ios::binary);
  if (!f) throw Error(file + ": cannot open the plan's spec");
  std::stringstream ss;
  ss << f.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::exception& e) {
    throw Error(file + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw Error(file + ": expected a JSON object");
  const SpecReader r(file);
  Plan p;
  std::error_code ec;
  p.program = fs::read_symlink("/proc/self/exe", ec).string();
  if (ec) p.program = "synmov";
  std::vector<std::string> extra;
  for (const auto& [k, v] : j.items()) {
    if (k == "out") {
      p.out = fs::absolute(r.string(v, k)).lexically_normal().string();
    } else if (k == "scene") {
      p.dataset_args.insert(p.dataset_args.begin(),
                            fs::absolute(r.string(v, k)).lexically_normal().string());
    } else if (k == "frames" || k == "size" || k == "format" || k == "image_format") {
      const std::string opt = k == "image_format" ? "--image-format" : "--" + k;
      p.dataset_args.push_back(opt);
      p.dataset_args.push_back(r.string(v, k));
    } else if (k == "cameras") {
      std::string list;
      if (!v.is_array() || v.empty()) r.fail(k, "expected a non-empty list of camera ids");
      for (const nlohmann::json& c : v) list += (list.empty() ? "" : ",") + r.string(c, k);
      p.dataset_args.push_back("--cameras");
      p.dataset_args.push_back(list);
    } else if (k == "dataset_args") {
      if (!v.is_array()) r.fail(k, "expected a list of words");
      for (const nlohmann::json& w : v) {
        const std::string word = r.string(w, k);
        if (word == "--out" || word == "--shard" || word == "--checkpoints" ||
            word.rfind("--out=", 0) == 0 || word.rfind("--shard=", 0) == 0 ||
            word.rfind("--checkpoints=", 0) == 0)
          r.fail(k, "'" + word +
                        "' is the plan's own (use \"out\", \"shards\" and \"checkpoint_every\")");
        extra.push_back(word);
      }
    } else if (k == "shards") {
      p.shards = r.integer(v, k, 1, kMaxShards);
    } else if (k == "synmov") {
      p.program = r.string(v, k);
    } else if (k == "job_name") {
      p.job_name = r.string(v, k);
      if (!std::regex_match(p.job_name, std::regex("[A-Za-z0-9_.-]+")))
        r.fail(k, "letters, digits, '_', '.', '-' only");
    } else if (k == "partition") {
      p.partition = r.string(v, k);
      if (!std::regex_match(p.partition, std::regex("[A-Za-z0-9_.,-]+")))
        r.fail(k, "letters, digits, '_', '.', ',', '-' only");
    } else if (k == "logs") {
      p.logs = fs::absolute(r.string(v, k)).lexically_normal().string();
    } else if (k == "render") {
      p.render = r.resources(v, k, p.render);
    } else if (k == "merge") {
      p.merge = r.resources(v, k, p.merge);
    } else if (k == "simulate") {
      p.simulate = r.resources(v, k, p.simulate);
    } else if (k == "checkpoint_every") {
      if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0 ||
          (v.get<double>() > 0 && v.get<double>() < 1e-3) || v.get<double>() > 1e6)
        r.fail(k, "expected seconds of scene time in [1e-3, 1e6], or 0 for no checkpoints");
      p.checkpoint_every = v.get<double>();
    } else {
      r.fail(k, "unknown field (see synmov slurm --help)");
    }
  }
  if (p.out.empty()) r.fail("out", "missing: the dataset folder every node writes to");
  if (p.logs.empty()) p.logs = p.out + ".slurm";
  p.dataset_args.insert(p.dataset_args.end(), extra.begin(), extra.end());
  // The options must be ones `synmov dataset` takes: checked now, not on the cluster.
  std::vector<std::string> words = {"dataset"};
  words.insert(words.end(), p.dataset_args.begin(), p.dataset_args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  DatasetRange range;
  try {
    range = parse_dataset_range(int(argv.size()), argv.data());
  } catch (const UsageError& e) {
    throw Error(file + ": the dataset options it gives are not valid: " + e.what());
  }
  // The simulate job runs the scene the shards render, however the spec names it ("scene", or a
  // scene file among "dataset_args"): checkpoints of another scene would stop every shard.
  p.scene = range.scene_path;
  // The simulate job covers frames 0 .. last - 1 (a shard poses up to its own last frame). The
  // scene is read now, for its fps and so that a bad scene is said here, not on the cluster.
  if (p.checkpoint_every > 0) {
    Scene scene;
    try {
      scene = range.scene_path.empty() ? builtin_museum() : load_scene(range.scene_path);
    } catch (const Error& e) {
      throw Error(file + ": field 'scene': " + e.what());
    }
    const long every = std::max(1L, std::lround(p.checkpoint_every * scene.fps));
    if (range.last - 1 >= every) {  // simulate writes frames every, 2 every, .. <= last - 1
      p.duration = double(range.last - 1) / scene.fps;
      p.simulate_out = p.out + ".simulate";
    }
  }
  return p;
}

std::string header(const Plan& p, const std::string& what, const Resources& r) {
  std::string s = "#!/bin/bash\n";
  s += "#SBATCH --job-name=" + p.job_name + "-" + what + "\n";
  if (!p.partition.empty()) s += "#SBATCH --partition=" + p.partition + "\n";
  s += "#SBATCH --ntasks=1\n";
  s += "#SBATCH --cpus-per-task=" + std::to_string(r.cpus) + "\n";
  s += "#SBATCH --mem=" + r.mem + "\n";
  s += "#SBATCH --time=" + r.time + "\n";
  return s;
}

std::string simulate_script(const Plan& p) {
  std::string s = header(p, "simulate", p.simulate);
  s += "#SBATCH --output=" + p.logs + "/simulate-%j.log\n";
  s += "#SBATCH --requeue\n#SBATCH --open-mode=append\n";
  s += "# The crowd of the first " + format_double(p.duration) +
       " s, once, with an exact checkpoint every " + format_double(p.checkpoint_every) +
       " s of scene time (docs/checkpoints.md);\n# each render shard starts from the latest one "
       "before its first frame. A rerun writes the same bytes.\n";
  s += "set -eu\n";
  s += "exec " + shell_quote(p.program) + " simulate";
  if (!p.scene.empty()) s += " " + shell_quote(p.scene);
  s += " --duration " + format_double(p.duration) + " --checkpoint-every " +
       format_double(p.checkpoint_every) +
       " --threads \"${SLURM_CPUS_PER_TASK:-1}\" --quiet --out " + shell_quote(p.simulate_out) +
       "\n";
  return s;
}

std::string render_script(const Plan& p) {
  std::string s = header(p, "render", p.render);
  s += "#SBATCH --array=0-" + std::to_string(p.shards - 1) + "\n";
  s += "#SBATCH --output=" + p.logs + "/render-%A_%a.log\n";
  // A preempted or failed task may run again: it renders only what its records lack.
  s += "#SBATCH --requeue\n#SBATCH --open-mode=append\n";
  s += "# Shard $SLURM_ARRAY_TASK_ID of " + std::to_string(p.shards) +
       ": a contiguous run of the dataset's (frame, camera) items (docs/scale-out.md).\n";
  if (!p.simulate_out.empty())
    s += "# Submitted with --dependency=afterok:<simulate job id> (submit.sh): it starts from the "
         "latest checkpoint\n# at or before its first frame.\n";
  s += "set -eu\n";
  s += "exec " + shell_quote(p.program) + " dataset";
  for (const std::string& a : p.dataset_args) s += " " + shell_quote(a);
  if (!p.simulate_out.empty())
    s += " --checkpoints " + shell_quote(p.simulate_out + "/checkpoints");
  s += " --threads \"${SLURM_CPUS_PER_TASK:-1}\" --out " + shell_quote(p.out) +
       " --shard \"${SLURM_ARRAY_TASK_ID}/" + std::to_string(p.shards) + "\"\n";
  return s;
}

std::string merge_script(const Plan& p) {
  std::string s = header(p, "merge", p.merge);
  s += "#SBATCH --output=" + p.logs + "/merge-%j.log\n";
  s += "# Submitted with --dependency=afterok:<render array job id> (submit.sh).\n";
  s += "set -eu\n";
  s += "exec " + shell_quote(p.program) + " dataset merge " + shell_quote(p.out) + "\n";
  return s;
}

std::string submit_script(const Plan& p, const std::string& dir) {
  // sbatch opens the jobs' logs before the scripts run: their folder must exist.
  std::string s = "#!/bin/bash\n# Submits the plan: ";
  s += p.simulate_out.empty() ? "the render array, then the merge after it.\n"
                              : "the simulate job, the render array after it, then the merge.\n";
  s += "set -eu\nmkdir -p " + shell_quote(p.logs) + "\ncd " + shell_quote(dir) + "\n";
  if (!p.simulate_out.empty())
    s += "simulate=$(sbatch --parsable simulate.sbatch)\nsimulate=${simulate%%;*}\n"
         "render=$(sbatch --parsable --dependency=afterok:${simulate} render.sbatch)\n";
  else
    s += "render=$(sbatch --parsable render.sbatch)\n";
  s += "render=${render%%;*}\nmerge=$(sbatch --parsable --dependency=afterok:${render} "
       "merge.sbatch)\n";
  if (!p.simulate_out.empty()) s += "echo \"simulate: ${simulate}\"\n";
  s += "echo \"render array: ${render}\"\necho \"merge: ${merge%%;*}\"\n";
  return s;
}

// Runs `command` through the shell, returns its stdout; throws Error naming it on failure.
std::string run_capture(const std::string& command) {
  std::FILE* f = ::popen(command.c_str(), "r");
  if (!f) throw Error("cannot run: " + command);
  std::string out;
  char buf[512];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, f)) out.append(buf, n);
  const int status = ::pclose(f);
  if (status != 0)
    throw Error("'" + command + "' failed (exit status " +
                std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  return out;
}

// sbatch --parsable prints "<job id>[;<cluster>]".
std::string parse_job_id(const std::string& printed, const std::string& command) {
  std::smatch m;
  if (!std::regex_search(printed, m, std::regex("^\\s*([0-9]+)(;[^\\s]*)?\\s*$")))
    throw Error("'" + command + "' printed '" + printed + "', not a job id (sbatch --parsable)");
  return m[1].str();
}

}  // namespace

void parse_slurm_options(int argc, char** argv) {
  (void)parse_args(argc, argv);
}

int run_slurm_command(int argc, char** argv) {
  SlurmArgs args;
  if (const int rc = parse_command_line("slurm", kUsage, parse_args, argc, argv, args); rc >= 0)
    return rc;
  const Plan plan = read_plan(args.spec);
  // In the order they run.
  std::vector<std::pair<std::string, std::string>> scripts;
  if (!plan.simulate_out.empty()) scripts.emplace_back("simulate.sbatch", simulate_script(plan));
  scripts.emplace_back("render.sbatch", render_script(plan));
  scripts.emplace_back("merge.sbatch", merge_script(plan));
  std::string dir = args.out;
  if (dir.empty() && args.submit) dir = plan.logs;
  if (dir.empty()) {
    for (const auto& [name, text] : scripts)
      std::printf("# ---- %s ----\n%s\n", name.c_str(), text.c_str());
    std::printf("# ---- submit.sh ----\n%s", submit_script(plan, ".").c_str());
    return 0;
  }
  dir = fs::absolute(dir).lexically_normal().string();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create folder: " + ec.message());
  fs::create_directories(plan.logs, ec);  // sbatch opens the logs before the script runs
  if (ec) throw Error(plan.logs + ": cannot create folder: " + ec.message());
  for (const auto& [name, text] : scripts) write_file_atomic(fs::path(dir) / name, text);
  write_file_atomic(fs::path(dir) / "submit.sh", submit_script(plan, dir));
  fs::permissions(fs::path(dir) / "submit.sh", fs::perms::owner_exec | fs::perms::group_exec,
                  fs::perm_options::add);
  if (!args.submit) {
    std::printf("synmov slurm: %srender.sbatch (array of %d), merge.sbatch, submit.sh -> %s\n",
                plan.simulate_out.empty() ? "" : "simulate.sbatch, ", plan.shards, dir.c_str());
    return 0;
  }
  const std::string sbatch = shell_quote(args.sbatch) + " --parsable ";
  std::string render_cmd = sbatch;
  if (!plan.simulate_out.empty()) {
    const std::string simulate_cmd = sbatch + shell_quote(dir + "/simulate.sbatch");
    const std::string simulate_id = parse_job_id(run_capture(simulate_cmd), simulate_cmd);
    std::printf("simulate: %s\n", simulate_id.c_str());
    std::fflush(stdout);
    render_cmd += "--dependency=afterok:" + simulate_id + " ";
  }
  render_cmd += shell_quote(dir + "/render.sbatch");
  const std::string render_id = parse_job_id(run_capture(render_cmd), render_cmd);
  const std::string merge_cmd =
      sbatch + "--dependency=afterok:" + render_id + " " + shell_quote(dir + "/merge.sbatch");
  const std::string merge_id = parse_job_id(run_capture(merge_cmd), merge_cmd);
  std::printf("render array: %s\nmerge: %s\n", render_id.c_str(), merge_id.c_str());
  return 0;
}

}  // namespace synmov::apps
