// End-to-end checks of the synmov program: what a user sees on good and bad input.
#include <doctest/doctest.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <synmov/lib.h>
#include <synmov/world.h>

namespace fs = std::filesystem;

namespace {

struct Run {
  int exit_code;
  std::string output;  // stdout and stderr together
};

Run run_synmov(const std::string& args) {
  const std::string cmd = std::string(SYNMOV_EXE) + " " + args + " 2>&1";
  Run r{-1, {}};
  FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(SYNMOV_BINARY_DIR) / "test-scratch" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}

}  // namespace

TEST_SUITE("apps") {
  TEST_CASE("render writes every channel and the calibration of a camera") {
    const fs::path dir = scratch("render_ok");
    const synmov::Scene museum = synmov::builtin_museum();
    const std::string cam = museum.cameras.front().id;
    const Run r = run_synmov("render --cameras " + cam +
                             " --frames 0:2 --channels all --size 160x120 --threads 2 --quiet "
                             "--out " +
                             (dir / "out").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const fs::path c = dir / "out" / cam;
    for (const char* f : {"rgb/000000.png", "rgb/000001.png", "depth/000001.exr",
                          "instance/000000.png", "instance_vis/000000.png", "object/000001.png",
                          "object_vis/000001.png", "calibration.json"})
      CHECK_MESSAGE(fs::exists(c / f), f);
    CHECK(fs::exists(dir / "out" / "objects.json"));
    const auto rgb = synmov::read_image8(c / "rgb" / "000000.png");
    CHECK(rgb.width == 160);
    CHECK(rgb.height == 120);
    CHECK(rgb.channels == 3);
    const auto depth = synmov::read_imagef(c / "depth" / "000000.exr");
    CHECK(depth.channels == 1);
    std::ifstream calib(c / "calibration.json");
    const auto j = nlohmann::json::parse(calib);
    CHECK(j.at("width") == 160);
    CHECK(j.at("K").at(0).at(0).get<double>() > 0.0);
    // Nothing half-written stays behind.
    for (const auto& e : fs::recursive_directory_iterator(dir / "out"))
      CHECK_MESSAGE(e.path().filename().string().find(".tmp-") == std::string::npos,
                    e.path().string());
  }

  TEST_CASE("a scene with an unknown key is refused, named, and writes nothing") {
    const fs::path dir = scratch("render_bad_key");
    auto j = nlohmann::json::parse(synmov::builtin_museum_json());
    j["cameras"][0]["focal_length_typo"] = 3;
    write_text(dir / "bad.json", j.dump());
    const Run r =
        run_synmov("render " + (dir / "bad.json").string() + " --out " + (dir / "out").string());
    CHECK(r.exit_code != 0);
    CHECK(r.output.find("bad.json") != std::string::npos);
    CHECK(r.output.find("/cameras/0") != std::string::npos);
    CHECK(r.output.find("focal_length_typo") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "out"));
  }

  TEST_CASE("an impossible camera is refused before any output") {
    const fs::path dir = scratch("render_bad_camera");
    auto j = nlohmann::json::parse(synmov::builtin_museum_json());
    auto& cam = j["cameras"][0];
    if (cam.contains("K"))
      cam["K"][0] = -100.0;
    else
      cam["hfov_deg"] = 0.0;
    write_text(dir / "bad.json", j.dump());
    const Run r =
        run_synmov("render " + (dir / "bad.json").string() + " --out " + (dir / "out").string());
    CHECK(r.exit_code != 0);
    CHECK(r.output.find("/cameras/0") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "out"));
  }

  TEST_CASE("bad options are refused with the option named") {
    const fs::path dir = scratch("render_bad_options");
    const std::string out = " --out " + (dir / "out").string();
    for (const char* args :
         {"render --frames 5:2", "render --size 0x10", "render --channels rgb,sound",
          "render --threads many", "render --cameras nosuchcamera", "render --backend vulkan",
          "render --what"}) {
      const Run r = run_synmov(std::string(args) + out);
      INFO(args, r.output);
      CHECK(r.exit_code != 0);
      CHECK_FALSE(fs::exists(dir / "out"));
    }
    const Run missing = run_synmov("render /nonexistent/scene.json" + out);
    CHECK(missing.exit_code != 0);
    CHECK(missing.output.find("/nonexistent/scene.json") != std::string::npos);
  }
}

TEST_SUITE("apps") {
  TEST_CASE("fields writes a heat map and a leader tour; a bad exhibit writes nothing") {
    const fs::path dir = scratch("fields");
    const synmov::Scene museum = synmov::builtin_museum();
    const std::string exhibit = museum.exhibits.front().id;
    const Run heat = run_synmov("fields --exhibit " + exhibit + " --cell 0.2 --out " +
                                (dir / "field.png").string());
    INFO(heat.output);
    CHECK(heat.exit_code == 0);
    const auto img = synmov::read_image8(dir / "field.png");
    CHECK(img.width > 0);
    const std::string group = museum.groups.front().id;
    const Run tour = run_synmov("fields --leader " + group + " --duration 60 --cell 0.2 --out " +
                                (dir / "tour.png").string());
    INFO(tour.output);
    CHECK(tour.exit_code == 0);
    CHECK(fs::exists(dir / "tour.png"));
    const Run bad =
        run_synmov("fields --exhibit no_such_exhibit --out " + (dir / "bad.png").string());
    CHECK(bad.exit_code != 0);
    CHECK(bad.output.find("no_such_exhibit") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "bad.png"));
  }

  TEST_CASE("strip writes a contact sheet of one person through every class") {
    const fs::path dir = scratch("strip");
    const Run r = run_synmov("strip --out " + (dir / "strip.png").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto img = synmov::read_image8(dir / "strip.png");
    CHECK(img.width > img.height / 4);
  }
}

TEST_SUITE("apps") {
  TEST_CASE("simulate writes the same trajectories on 1 and 2 threads") {
    const fs::path dir = scratch("simulate");
    std::string csv[2];
    for (int threads : {1, 2}) {
      const fs::path out = dir / ("t" + std::to_string(threads));
      const Run r = run_synmov("simulate --duration 8 --threads " + std::to_string(threads) +
                               " --quiet --out " + out.string());
      INFO(r.output);
      REQUIRE(r.exit_code == 0);
      CHECK(fs::exists(out / "paths.png"));
      std::ifstream f(out / "trajectories.csv");
      csv[threads - 1].assign(std::istreambuf_iterator<char>(f), {});
    }
    CHECK(csv[0].rfind("time,id,group,x,y,vx,vy,heading,anim,dominant", 0) == 0);
    CHECK(std::count(csv[0].begin(), csv[0].end(), '\n') > 10);
    CHECK(csv[0] == csv[1]);
  }

  TEST_CASE("simulate --checkpoint-every writes the World's checkpoints at whole frames") {
    const fs::path dir = scratch("simulate_checkpoints");
    const fs::path out = dir / "out";
    // --dt 0.1 is not the museum's 1 / 25 s: checkpoints are of World frames all the same.
    const Run r = run_synmov(
        "simulate --duration 4.1 --dt 0.1 --checkpoint-every 1.5 --threads 2 "
        "--out " +
        out.string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("wrote 2 checkpoints every 38 frames") != std::string::npos);
    // round(1.5 * 25) = 38 frames; frames 38 and 76 lie within 4.1 s, 114 does not.
    CHECK(fs::exists(out / "checkpoints" / "frame_00000038.ckpt"));
    CHECK(fs::exists(out / "checkpoints" / "frame_00000076.ckpt"));
    CHECK(!fs::exists(out / "checkpoints" / "frame_00000114.ckpt"));
    CHECK(synmov::checkpoint_file_name(76) == "frame_00000076.ckpt");
    synmov::World fresh(synmov::builtin_museum(), synmov::WorldOptions{true, 1});
    CHECK(fresh.restore_checkpoint(out / "checkpoints" / "frame_00000076.ckpt") == 76);
    synmov::World own(synmov::builtin_museum(), synmov::WorldOptions{true, 1});
    own.people_at(76);
    CHECK(fresh.checkpoint() == own.checkpoint());
    const Run bad = run_synmov("simulate --checkpoint-every 0 --out " + out.string());
    CHECK(bad.exit_code == 2);
  }
}

// Output containment, interruption and crash safety: what a hostile scene or a killed run can
// and cannot do to the file system (issue 14).
namespace {

// Starts `synmov args...` with stdout and stderr into `log`; returns the child's pid.
pid_t spawn_synmov(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv_s = {SYNMOV_EXE};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    for (std::string& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

// Waits for `pid` at most `seconds`; kills it (and fails) past that. Returns the wait status.
int wait_bounded(pid_t pid, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > end) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      FAIL("synmov did not stop within " << seconds << " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return status;
}

// Waits until the program started as `pid` catches `sig` (its SigCgt mask in /proc/<pid>/status
// has the bit), at most `seconds`: a signal sent earlier would meet the default action, however
// slowly the loaded machine starts the program. The mask is read only once the child runs
// synmov (its /proc/<pid>/exe): between fork and exec it still has this test's handlers
// (doctest catches SIGINT), which exec resets. Returns false when it never does.
bool wait_until_catching(pid_t pid, int sig, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  const fs::path exe = fs::canonical(SYNMOV_EXE);
  while (std::chrono::steady_clock::now() < end) {
    std::error_code ec;
    if (fs::read_symlink("/proc/" + std::to_string(pid) + "/exe", ec) != exe) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    std::ifstream st("/proc/" + std::to_string(pid) + "/status");
    std::string line;
    while (std::getline(st, line))
      if (line.rfind("SigCgt:", 0) == 0 &&
          ((std::stoull(line.substr(7), nullptr, 16) >> (sig - 1)) & 1u))
        return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

bool any_png(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".png" && !synmov::is_temporary_name(e.path().filename().string()))
      return true;
  return false;
}

// Every final file under `dir` reads completely with our reader, and the last image of each
// folder (the one a kill is likeliest to have caught) with oiiotool too, another program over
// the same file; returns the number of temporaries seen.
int check_final_files(const fs::path& dir) {
  int temporaries = 0;
  std::map<fs::path, fs::path> last_image;  // folder -> greatest final image name
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    if (synmov::is_temporary_name(name)) {
      ++temporaries;
      continue;
    }
    const std::string ext = e.path().extension().string();
    if (ext == ".json") {
      std::ifstream f(e.path());
      CHECK_NOTHROW((void)nlohmann::json::parse(f));
      continue;
    }
    if (ext == ".xml") {  // calibration FileStorage (docs/lens.md): whole when it is closed
      std::ifstream f(e.path());
      const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
      const std::string end = "</opencv_storage>\n";
      CHECK_MESSAGE(text.size() >= end.size(), e.path().string());
      if (text.size() >= end.size())
        CHECK(text.compare(text.size() - end.size(), end.size(), end) == 0);
      continue;
    }
    if (name == synmov::kManifestName) {
      // Written last, atomically: every file it lists is there with its bytes (files written
      // after it by an unfinished run are not listed yet).
      const synmov::ManifestCheck c = synmov::verify_manifest(e.path().parent_path());
      CHECK_MESSAGE(c.ok(true), e.path().string());
      continue;
    }
    if (ext == ".exr")
      CHECK_NOTHROW((void)synmov::read_imagef(e.path()));
    else
      CHECK_NOTHROW((void)synmov::read_image16(e.path()));
    fs::path& last = last_image[e.path().parent_path()];
    last = std::max(last, e.path());
  }
  if (std::system("command -v oiiotool > /dev/null 2>&1") == 0)
    for (const auto& entry : last_image) {
      // Not a structured binding: clang 14 cannot capture one in CHECK_MESSAGE's lambda.
      const fs::path& file = entry.second;
      const std::string cmd = "oiiotool '" + file.string() + "' --printstats > /dev/null 2>&1";
      CHECK_MESSAGE(std::system(cmd.c_str()) == 0, file.string());
    }
  return temporaries;
}

// Everything below `dir`, as relative paths: to see that nothing appeared outside --out.
std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    names.insert(e.path().lexically_relative(dir).string());
  return names;
}

}  // namespace

TEST_SUITE("apps") {
  TEST_CASE("a camera id of '..' is refused and a render never writes outside --out") {
    const fs::path dir = scratch("containment");
    const fs::path sandbox = dir / "sandbox";
    fs::create_directories(sandbox);
    auto j = nlohmann::json::parse(synmov::builtin_museum_json());
    j["cameras"][0]["id"] = "..";
    write_text(dir / "dotdot.json", j.dump());
    const auto before = listing(dir);
    const Run r = run_synmov("render " + (dir / "dotdot.json").string() + " --out " +
                             (sandbox / "out").string());
    CHECK(r.exit_code == 1);
    CHECK(r.output == "synmov render: error: " + (dir / "dotdot.json").string() +
                          ": /cameras/0/id: id '..' must not start with '.' (ids become file "
                          "and folder names)\n");
    CHECK(listing(dir) == before);

    // A folder under --out that is a symlink to elsewhere is refused too, before any image.
    const synmov::Scene museum = synmov::builtin_museum();
    const std::string cam = museum.cameras.front().id;
    fs::create_directories(sandbox / "out");
    fs::create_directories(dir / "elsewhere");
    fs::create_directory_symlink(dir / "elsewhere", sandbox / "out" / cam);
    const Run s = run_synmov("render --cameras " + cam + " --size 32x24 --quiet --out " +
                             (sandbox / "out").string());
    CHECK(s.exit_code == 1);
    CHECK(s.output.find("resolves outside the output folder") != std::string::npos);
    CHECK(fs::is_empty(dir / "elsewhere"));
  }

  TEST_CASE("duplicate --cameras and frames past 1e6 s of scene time are refused") {
    const fs::path dir = scratch("render_bounds");
    const synmov::Scene museum = synmov::builtin_museum();
    const std::string cam = museum.cameras.front().id;
    const std::string out = " --out " + (dir / "out").string();
    const Run dup = run_synmov("render --cameras " + cam + "," + cam + out);
    CHECK(dup.exit_code == 2);
    CHECK(dup.output.rfind("synmov render: --cameras: '" + cam + "' is given twice\n", 0) == 0);
    const Run far = run_synmov("render --frames 99999999:100000000" + out);
    CHECK(far.exit_code == 1);
    CHECK(far.output ==
          "synmov render: error: --frames: frame 99999999 is at 3999999.96 s at the scene's 25 "
          "fps; the limit is 1e6 s of scene time\n");
    const Run steps = run_synmov("simulate --duration 1e6 --dt 1e-4" + out);
    CHECK(steps.exit_code == 2);
    CHECK(steps.output.rfind("synmov simulate: --duration / --dt: 10000000000 steps; the limit "
                             "is 1000000 (raise --dt or shorten --duration)\n",
                             0) == 0);
    CHECK_FALSE(fs::exists(dir / "out"));
    // simulate holds its CSV in memory: people x steps is bounded before the work.
    auto j = nlohmann::json::parse(synmov::builtin_museum_json());
    j["groups"][0]["size"] = 1000;
    write_text(dir / "crowded.json", j.dump());
    const Run crowded =
        run_synmov("simulate " + (dir / "crowded.json").string() + " --duration 1000" + out);
    CHECK(crowded.exit_code == 1);
    CHECK(crowded.output.find("the limit is 2e+07") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "out"));
  }

  TEST_CASE("Ctrl-C stops a render at a frame boundary: whole files, no temporaries, exit 130") {
    const fs::path dir = scratch("sigint");
    const synmov::Scene museum = synmov::builtin_museum();
    const std::string cam = museum.cameras.front().id;
    const fs::path out = dir / "out";
    const pid_t pid =
        spawn_synmov({"render", "--cameras", cam, "--frames", "0:20000", "--size", "64x48",
                      "--threads", "1", "--channels", "rgb,depth,instance", "--out", out.string()},
                     dir / "log.txt");
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!any_png(out / cam / "rgb") && std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ::kill(pid, SIGINT);
    const int status = wait_bounded(pid, 20.0);
    std::ifstream log(dir / "log.txt");
    const std::string text(std::istreambuf_iterator<char>(log), {});
    INFO(text);
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 130);
    CHECK(text.find("interrupted by signal 2 after") != std::string::npos);
    CHECK(check_final_files(out) == 0);
  }

  TEST_CASE("kill -9 at any moment leaves only whole files, and a rerun succeeds") {
    const fs::path dir = scratch("kill9");
    const synmov::Scene museum = synmov::builtin_museum();
    const std::string cam = museum.cameras.front().id;
    const fs::path out = dir / "out";
    const std::vector<std::string> args = {
        "render",    "--cameras", cam,          "--frames", "0:400",   "--size", "64x48",
        "--threads", "1",         "--channels", "all",      "--quiet", "--out",  out.string()};
    // Into the same folder each time, as a user rerunning after a crash would.
    for (const int ms : {0, 40, 150, 400, 700, 1100, 1600}) {
      const pid_t pid = spawn_synmov(args, dir / "log.txt");
      std::this_thread::sleep_for(std::chrono::milliseconds(ms));
      ::kill(pid, SIGKILL);
      int status = 0;
      ::waitpid(pid, &status, 0);
      if (fs::exists(out)) check_final_files(out);
    }
    // Temporaries a killed run left are removed by the next run into the same folder.
    std::vector<std::string> short_args = args;
    short_args[4] = "0:3";
    const pid_t pid = spawn_synmov(short_args, dir / "log.txt");
    const int status = wait_bounded(pid, 60.0);
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 0);
    CHECK(check_final_files(out) == 0);
    CHECK(fs::exists(out / cam / "rgb" / "000002.png"));
  }
}

TEST_SUITE("apps") {
  TEST_CASE("Ctrl-C stops simulate at a step: exit 130, nothing written") {
    const fs::path dir = scratch("sigint_simulate");
    const fs::path out = dir / "out";
    const pid_t pid =
        spawn_synmov({"simulate", "--duration", "30000", "--threads", "1", "--out", out.string()},
                     dir / "log.txt");
    REQUIRE(wait_until_catching(pid, SIGINT, 30.0));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ::kill(pid, SIGINT);
    const int status = wait_bounded(pid, 20.0);
    std::ifstream log(dir / "log.txt");
    const std::string text(std::istreambuf_iterator<char>(log), {});
    INFO(text);
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 130);
    CHECK(text.find("synmov simulate: interrupted by signal 2 at ") != std::string::npos);
    CHECK(text.find("simulated s; nothing written") != std::string::npos);
    CHECK((!fs::exists(out) || fs::is_empty(out)));
  }

  TEST_CASE("Ctrl-C stops fields between two fields: exit 130, nothing written") {
    const fs::path dir = scratch("sigint_fields");
    const fs::path out = dir / "out";
    fs::create_directories(out);
    // Fine cells: some seconds per field, so the signal lands while fields are computed.
    const pid_t pid = spawn_synmov(
        {"fields", "--leader", "family", "--cell", "0.02", "--out", (out / "tour.png").string()},
        dir / "log.txt");
    REQUIRE(wait_until_catching(pid, SIGINT, 30.0));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ::kill(pid, SIGINT);
    const int status = wait_bounded(pid, 120.0);
    std::ifstream log(dir / "log.txt");
    const std::string text(std::istreambuf_iterator<char>(log), {});
    INFO(text);
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 130);
    CHECK(text.find("synmov fields: interrupted by signal 2; nothing written") !=
          std::string::npos);
    CHECK(fs::is_empty(out));
  }

  TEST_CASE("write_manifest writes known hashes as given and hashes only the other files") {
    const fs::path dir = scratch("manifest_known");
    write_text(dir / "a.txt", "abc");
    write_text(dir / "b.txt", "abc");
    // SHA-256("abc"), FIPS 180-2's example; the known entry for a.txt says another hash (that
    // of the empty string, also FIPS's): it is written as given, the file is not read.
    const std::string abc = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";
    const std::string empty = "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855";
    synmov::write_manifest(dir, {{"a.txt", empty}}, {"b.txt"});
    std::ifstream f(dir / synmov::kManifestName);
    const std::string text(std::istreambuf_iterator<char>(f), {});
    CHECK(text == empty + "  a.txt\n" + abc + "  b.txt\n");
    const synmov::ManifestCheck c = synmov::verify_manifest(dir);
    CHECK(c.differing == std::vector<std::string>{"a.txt"});
    CHECK_THROWS_WITH_AS(synmov::write_manifest(dir, {{"../x", abc}}, {}),
                         "write_manifest: '../x' is a path with an empty, . or .. part",
                         synmov::Error);
    CHECK_THROWS_WITH_AS(synmov::write_manifest(dir, {{"a.txt", "nothex"}}, {}),
                         "write_manifest: 'a.txt': not a SHA-256", synmov::Error);
  }
}
