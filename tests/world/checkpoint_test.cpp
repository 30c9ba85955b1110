// world/: exact checkpoints. A World restored from a checkpoint of frame k and then asked for
// later frames gives them byte for byte as the World that never stopped does (people entering,
// present and gone; any thread count); damaged, truncated, foreign or other-scene checkpoints
// are refused with an Error that says which and what.
#include <doctest/doctest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <synmov/raster.h>
#include <synmov/world.h>

namespace {

template <class T>
void append(std::string& out, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  out.append(reinterpret_cast<const char*>(&n), sizeof n);
  if (!v.empty()) out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}
template <class T>
void append_pod(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

// Every byte of a frame's people: meshes (positions, normals, uvs, indices, ids, light) and
// materials, and each person's state. Equal strings = bit-identical frames.
std::string frame_bytes(const synmov::FrameContent& c) {
  std::string out;
  append_pod(out, c.frame);
  append_pod(out, c.time);
  for (const synmov::Mesh& m : c.dynamic) {
    append(out, m.positions);
    append(out, m.normals);
    append(out, m.uvs);
    append(out, m.indices);
    append_pod(out, m.material);
    append_pod(out, m.instance_id);
    append_pod(out, m.object_id);
    append_pod(out, m.chart);
    append_pod(out, m.light_factor);
    append_pod(out, m.indirect);
  }
  for (const synmov::Material& m : c.dynamic_materials) {
    append_pod(out, m.albedo);
    append_pod(out, m.texture);
  }
  for (const synmov::PersonState& p : c.people) {
    append_pod(out, p.id);
    append_pod(out, int(p.role));
    append_pod(out, p.group);
    append_pod(out, p.placement);
    append_pod(out, p.position);
    append_pod(out, p.velocity);
    append_pod(out, p.heading);
    out += p.anim + '\n';
  }
  return out;
}

// Two rooms behind one door, a statue in the far one; three groups with short time budgets
// enter one after the other and leave through the door they came in by, and a placed person
// walks: within seconds people enter, stand, and leave.
synmov::Scene comings_and_goings(std::uint64_t seed = 7) {
  synmov::Scene s;
  s.name = "checkpoint-test";
  s.source = "<checkpoint test scene>";
  s.seed = seed;
  s.fps = 25;
  s.plan.rooms.push_back({"a", {{0, 0}, {8, 0}, {8, 6}, {0, 6}}});
  s.plan.rooms.push_back({"b", {{8, 0}, {16, 0}, {16, 6}, {8, 6}}});
  s.plan.doors.push_back({"in", {0, 3}, 1.2, 2.2});
  s.plan.doors.push_back({"ab", {8, 3}, 1.4, 2.2});
  synmov::Exhibit e;
  e.id = "statue";
  e.room = "a";
  e.at = {4, 3};
  e.size = {0.8, 0.8};
  e.labels = {"sculpture"};
  s.exhibits.push_back(e);
  auto group = [&](std::string id, int size, double entry, double budget) {
    synmov::VisitorGroup g;
    g.id = std::move(id);
    g.size = size;
    g.tastes = {{"sculpture", 1.0}};
    g.strategy = synmov::VisitStrategy::TimeLimited;
    g.entry_time = entry;
    g.entry_door = "in";
    g.time_budget = budget;
    g.speed = 1.2;
    s.groups.push_back(g);
  };
  group("quick", 3, 0.2, 2.0);
  group("pair", 2, 1.0, 2.5);
  group("late", 2, 3.0, 30.0);
  synmov::PersonPlacement p;
  p.id = "walker";
  p.at = {2, 1};
  p.velocity = {0.3, 0.05};
  s.people.push_back(p);
  return s;
}

synmov::WorldOptions no_bake(int threads) {
  synmov::WorldOptions o;
  o.threads = threads;
  o.texel_size = 0;
  return o;
}

int visitors_of(const synmov::FrameContent& c, int group) {
  int n = 0;
  for (const synmov::PersonState& p : c.people) n += p.group == group;
  return n;
}

std::string error_of(synmov::World& w, std::string_view bytes, const std::string& name) {
  try {
    w.restore_checkpoint(bytes, name);
  } catch (const synmov::Error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

// The commands of the driven-person checkpoint test, by the frame they are given after (the
// command takes effect at the next frame): visitor 1 walks to the statue's far room with its
// head turned, the placed walker (id 8) is pushed into the wall, then released.
void drive(synmov::World& w, int frame) {
  using synmov::PersonCommand;
  if (frame == 60) {
    PersonCommand c;
    c.id = 1;
    c.target = {12, 3};
    c.head_yaw = 0.5;
    w.command_person(c);
    c = PersonCommand{};
    c.id = 8;
    c.kind = PersonCommand::Kind::Velocity;
    c.target = {0, 1.0};
    w.command_person(c);
  }
  if (frame == 110) {
    PersonCommand c;
    c.id = 8;
    c.kind = PersonCommand::Kind::Release;
    w.command_person(c);
  }
}

TEST_SUITE("world") {
  TEST_CASE("a World resumed from a checkpoint with driven people gives every later frame") {
    const synmov::Scene scene = comings_and_goings();
    constexpr int kLast = 200, kSave = 80;
    synmov::World ref(scene, no_bake(1));
    if (!ref.visitor_groups_simulated()) return;  // a build without crowd/: no visitors
    std::vector<std::string> frames;
    for (int f = 0; f <= kLast; ++f) {
      frames.push_back(frame_bytes(ref.people_at(f)));
      drive(ref, f);
      if (f == 61) CHECK(ref.driven_people() == std::vector<std::uint16_t>{1, 8});
      if (f == 111) CHECK(ref.driven_people() == std::vector<std::uint16_t>{1});
    }
    std::string saved;
    {
      synmov::World saver(scene, no_bake(1));
      for (int f = 0; f <= kSave; ++f) {
        saver.people_at(f);
        drive(saver, f);
      }
      saved = saver.checkpoint();
    }
    synmov::World resumed(scene, no_bake(2));
    REQUIRE(resumed.restore_checkpoint(saved, "driven") == kSave);
    CHECK(resumed.driven_people() == std::vector<std::uint16_t>{1, 8});
    CHECK(frame_bytes(resumed.people_at(kSave)) == frames[kSave]);
    for (int f = kSave + 1; f <= kLast; ++f) {
      CAPTURE(f);
      REQUIRE(frame_bytes(resumed.people_at(f)) == frames[std::size_t(f)]);
      drive(resumed, f);
    }
    // The commands are in the log: the resumed World asked for an earlier frame replays them.
    CHECK(frame_bytes(resumed.people_at(150)) == frames[150]);
  }

  TEST_CASE("a World resumed from a checkpoint gives every later frame byte for byte") {
    const synmov::Scene scene = comings_and_goings();
    constexpr int kLast = 260;  // 10.4 s: the quick group is out through the door by about 9 s
    synmov::World ref(scene, no_bake(1));
    std::vector<std::string> frames;
    std::vector<synmov::FrameContent> content;
    for (int f = 0; f <= kLast; ++f) {
      content.push_back(ref.people_at(f));
      frames.push_back(frame_bytes(content.back()));
    }
    // The moments the test is about, found in the uninterrupted run.
    int first_in = -1, quick_gone = -1, pair_in = -1;
    for (int f = 1; f <= kLast; ++f) {
      if (first_in < 0 && visitors_of(content[f], 0) > 0) first_in = f;
      if (pair_in < 0 && visitors_of(content[f], 1) > 0) pair_in = f;
      if (quick_gone < 0 && visitors_of(content[f - 1], 0) > 0 && visitors_of(content[f], 0) == 0)
        quick_gone = f;
    }
    REQUIRE(first_in > 1);
    REQUIRE(pair_in > first_in);
    REQUIRE(quick_gone > 0);
    REQUIRE(quick_gone < kLast - 10);
    const std::vector<int> at = {0,           first_in - 1, first_in,       first_in + 3,
                                 pair_in + 1, quick_gone,   quick_gone + 5, kLast - 3};
    std::map<int, std::string> saved;
    {
      synmov::World saver(scene, no_bake(1));
      for (int k : at) {
        saver.people_at(k);
        CHECK(saver.people_frame() == k);
        saved[k] = saver.checkpoint();
      }
    }
    for (const auto& entry : saved) {
      const int k = entry.first;  // not a structured binding: CAPTURE's lambda captures it
      const std::string& bytes = entry.second;
      CAPTURE(k);
      synmov::World resumed(scene, no_bake(2));  // threads do not matter
      CHECK(resumed.restore_checkpoint(bytes, "frame " + std::to_string(k)) == k);
      CHECK(resumed.people_frame() == k);
      for (int f = k; f <= kLast; ++f) {
        CAPTURE(f);
        REQUIRE(frame_bytes(resumed.people_at(f)) == frames[std::size_t(f)]);
      }
      // A checkpoint of the resumed World is the same bytes as the uninterrupted World's.
      ref.people_at(kLast);
      CHECK(resumed.checkpoint() == ref.checkpoint());
    }
  }

  TEST_CASE("the museum resumed from checkpoint files renders the same frames") {
    const synmov::Scene museum = synmov::builtin_museum();
    constexpr int kLast = 50;
    // One folder per process: builds may run this test at the same time.
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("synmov_checkpoint_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    synmov::World ref(museum, synmov::WorldOptions{true, 1});
    std::vector<std::string> frames;
    for (int f = 0; f <= kLast; ++f) {
      frames.push_back(frame_bytes(ref.people_at(f)));
      if (f == 0 || f == 20 || f == 45)
        ref.save_checkpoint(dir / ("frame_" + std::to_string(f) + ".ckpt"));
    }
    const synmov::Camera cam = museum.cameras.front().resized(96, 72);
    auto r = synmov::make_software_renderer();
    synmov::RenderOptions opts;
    opts.channels = synmov::kChannelRgb | synmov::kChannelDepth | synmov::kChannelInstance |
                    synmov::kChannelShadow;
    const synmov::FrameBuffers want = ref.render(*r, kLast, cam, opts);
    // One World restores each in turn: a restore replaces whatever state it had.
    synmov::World resumed(museum, synmov::WorldOptions{true, 2});
    for (int k : {20, 0, 45}) {
      CAPTURE(k);
      CHECK(resumed.restore_checkpoint(dir / ("frame_" + std::to_string(k) + ".ckpt")) == k);
      for (int f = k; f <= kLast; ++f) REQUIRE(frame_bytes(resumed.people_at(f)) == frames[f]);
      const synmov::FrameBuffers got = resumed.render(*r, kLast, cam, opts);
      CHECK(got.rgb.pixels == want.rgb.pixels);
      CHECK(got.depth.pixels == want.depth.pixels);
      CHECK(got.instance.pixels == want.instance.pixels);
      CHECK(got.shadow.pixels == want.shadow.pixels);
    }
    std::filesystem::remove_all(dir);
  }

  TEST_CASE("damaged, truncated, foreign and other-scene checkpoints are refused by name") {
    const synmov::Scene scene = comings_and_goings();
    synmov::World w(scene, no_bake(1));
    CHECK_THROWS_WITH_AS(w.checkpoint(), doctest::Contains("before the first people_at"),
                         synmov::Error);
    w.people_at(40);
    const std::string good = w.checkpoint();
    REQUIRE(good.size() > 200);
    const std::string want40 = frame_bytes(w.people_at(41));
    w.people_at(30);  // a restart: the World is at frame 30 when the bad restores come

    auto refused = [&](std::string bytes, const std::string& part) {
      const std::string e = error_of(w, bytes, "bad.ckpt");
      CAPTURE(e);
      CHECK(contains(e, "checkpoint 'bad.ckpt': "));
      CHECK(contains(e, part));
      CHECK(w.people_frame() == 30);  // unchanged by a refused restore
    };
    // A byte changed anywhere past the version: the checksum says so.
    for (std::size_t i :
         {std::size_t(20), std::size_t(60), good.size() / 2, good.size() - 70, good.size() - 1}) {
      std::string bad = good;
      bad[i] = char(bad[i] ^ 0x10);
      CAPTURE(i);
      refused(bad, "damaged: the sha256 of its bytes is not the one it ends with");
    }
    for (std::size_t n : {std::size_t(0), std::size_t(5)})
      refused(good.substr(0, n), "truncated: " + std::to_string(n) + " bytes");
    for (std::size_t n : {std::size_t(8), std::size_t(11), std::size_t(50), std::size_t(90)})
      refused(good.substr(0, n), "truncated: ");
    for (std::size_t n : {std::size_t(100), good.size() / 2, good.size() - 64, good.size() - 1})
      refused(good.substr(0, n), "truncated: the header announces");
    refused(good + "x", "1 bytes after the end of the checkpoint");
    {
      std::string bad = good;
      bad[0] = 'X';
      refused(bad, "not a synmov checkpoint");
      refused("hello, world", "not a synmov checkpoint");
    }
    {
      std::string bad = good;
      const std::uint32_t next = synmov::World::kCheckpointVersion + 1;
      bad[8] = char(next);  // little-endian u32: the version after this build's
      refused(bad, "format version " + std::to_string(next) + ", this synmov reads version " +
                       std::to_string(synmov::World::kCheckpointVersion));
    }
    {
      synmov::World other(comings_and_goings(8), no_bake(1));  // another seed: another scene
      other.people_at(40);
      refused(other.checkpoint(), "made for another scene or other people options");
    }
    {
      // Checksummed but malformed state: a clear error, not a crash. The payload starts after
      // magic (8), version (4), key (64), frame (8) and size (8); its first byte says whether
      // a crowd follows.
      auto resealed = [&](std::size_t i, char v) {
        std::string bad = good.substr(0, good.size() - 64);
        bad[i] = v;
        const auto* p = reinterpret_cast<const std::uint8_t*>(bad.data());
        return bad + synmov::sha256_hex(std::span<const std::uint8_t>(p, bad.size()));
      };
      refused(resealed(92, 7), "crowd present is 7, not a boolean 0 or 1 at byte 92");
      refused(resealed(92, 0), "holds no crowd for a scene with visitor groups at byte 92");
      // Any byte of the state changed and resealed: restored or refused, never a crash.
      synmov::World fresh(scene, no_bake(1));
      for (std::size_t i = 92; i + 64 < good.size(); i += (good.size() - 156) / 48 + 1) {
        std::string bad = resealed(i, char(good[i] ^ 0x5a));
        try {
          fresh.restore_checkpoint(bad, "fuzz");
        } catch (const synmov::Error& e) {
          CHECK(contains(e.what(), "checkpoint 'fuzz"));
        }
      }
    }
    CHECK_THROWS_WITH_AS(w.restore_checkpoint(std::filesystem::path("/nonexistent/x.ckpt")),
                         "checkpoint '/nonexistent/x.ckpt': cannot be opened for reading",
                         synmov::Error);
    // After all that, the good one still restores and continues exactly.
    CHECK(w.restore_checkpoint(good, "good.ckpt") == 40);
    CHECK(frame_bytes(w.people_at(41)) == want40);
  }

  TEST_CASE("people and their checkpoints do not depend on the bake") {
    // `synmov simulate --checkpoint-every` writes checkpoints from an unbaked World; `synmov
    // dataset` resumes them in a baked one: the same people state, so the same key and bytes.
    synmov::World baked(synmov::builtin_museum(), synmov::WorldOptions{true, 1});
    synmov::World unbaked(synmov::builtin_museum(), no_bake(1));
    baked.people_at(150);
    unbaked.people_at(150);
    CHECK(baked.checkpoint_key() == unbaked.checkpoint_key());
    CHECK(baked.checkpoint() == unbaked.checkpoint());
  }

  TEST_CASE("the latest checkpoint at or before a frame is chosen by its file name") {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("synmov_checkpoint_pick_test_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    // Only "frame_" + at least 8 digits + ".ckpt" counts: a temporary, a short or non-numeric
    // name, and another extension are not checkpoints. The contents are not read.
    for (const char* name : {"frame_00000100.ckpt", "frame_00000200.ckpt", "frame_000000200.ckpt",
                             ".frame_00000150.ckpt.tmp-77", "frame_0000150.ckpt",
                             "frame_0000015x.ckpt", "frame_00000160.ckpt.bak"})
      std::ofstream(dir / name) << "x";
    using synmov::latest_checkpoint_at_or_before;
    CHECK_FALSE(latest_checkpoint_at_or_before(dir, 99).has_value());
    const auto at150 = latest_checkpoint_at_or_before(dir, 150);
    REQUIRE(at150.has_value());
    CHECK(at150->frame == 100);
    CHECK(at150->path == dir / "frame_00000100.ckpt");
    // A tie of two spellings goes to the smaller name, whatever order the folder lists them.
    const auto at200 = latest_checkpoint_at_or_before(dir, 1000000);
    REQUIRE(at200.has_value());
    CHECK(at200->frame == 200);
    CHECK(at200->path == dir / "frame_000000200.ckpt");
    CHECK(synmov::checkpoint_file_name(100) == "frame_00000100.ckpt");
    std::filesystem::remove_all(dir);
    CHECK_THROWS_WITH_AS(latest_checkpoint_at_or_before(dir, 10),
                         doctest::Contains("cannot read the checkpoints folder"), synmov::Error);
  }
}
