// `synmov fields`: pictures of an exhibit's interest field, or of a group leader's tour (plus
// its CSV), for a scene (default: the built-in museum).
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "cli_args.h"
#include "commands.h"
#include "output.h"
#include "synmov/fields.h"
#include "synmov/lib.h"

namespace synmov::apps {

int run_fields_command(int argc, char** argv);

namespace {

namespace fs = std::filesystem;
namespace sf = synmov::fields;

constexpr const char* kUsage =
    R"(usage: synmov fields [scene.json] (--exhibit ID | --leader GROUP) [options]

Interest fields of the paper's dominant-interest model (docs/fields.md), for a scene (default:
the built-in museum).

  --exhibit ID        heat map of exhibit ID's field lambda / (1 + D) over the floor plan
                      (darker = stronger attraction; walls, pedestals and the exhibit drawn)
  --leader GROUP      the tour of GROUP's leader, coloured by the dominant exhibit over time,
                      and a CSV (t,x,y,dominant,mode) beside the picture

options:
  --cell H            grid cell size in metres (default 0.1)
  --radius R          agent radius in metres: obstacles grow by it (default 0)
  --method NAME       paper (interest rays, default), dijkstra, fmm or exact
  --depression K      lambda factor per secondary emission, in (0, 1] (default 0.6)
  --duration T        seconds of tour to simulate after the group enters (default 900)
  --dt S              leader time step in seconds (default 0.1); at most 1e6 steps
  --size PX           pixels along the picture's longer side, up to 8192 (default 1024)
  --out PATH          picture (default field.png or tour.png)
  --csv PATH          tour CSV (default: --out with the extension .csv)
  --help              this text
)";

struct FieldsArgs {
  std::string scene_path, exhibit, leader;
  sf::GridOptions grid;
  sf::FieldOptions field;
  double duration = 900, dt = 0.1;
  int size = 1024;
  fs::path out, csv;
};

FieldsArgs parse(int argc, char** argv) {
  FieldsArgs a;
  ArgReader r(argc, argv);
  while (!r.done()) {
    bool option = false;
    const std::string t = r.next(option);
    if (common_token(t, option, &a.scene_path)) {
      continue;
    } else if (t == "--exhibit") {
      a.exhibit = r.value(t);
    } else if (t == "--leader") {
      a.leader = r.value(t);
    } else if (t == "--cell") {
      a.grid.cell_size = parse_double(t, r.value(t), 1e-4, 100.0);
    } else if (t == "--radius") {
      a.grid.agent_radius = parse_double(t, r.value(t), 0.0, 5.0);
    } else if (t == "--method") {
      const std::string m = r.value(t);
      try {
        a.field.method = sf::parse_field_method(m);
      } catch (const Error&) {
        throw UsageError("--method: '" + m + "' is not one of paper, dijkstra, fmm, exact");
      }
    } else if (t == "--depression") {
      a.field.depression = parse_double(t, r.value(t), 1e-6, 1.0);
    } else if (t == "--duration") {
      a.duration = parse_double(t, r.value(t), 0.0, 1e6);
    } else if (t == "--dt") {
      a.dt = parse_double(t, r.value(t), 1e-3, 60.0);
    } else if (t == "--size") {
      a.size = int(parse_int(t, r.value(t), 16, kMaxImageSide));
    } else if (t == "--out") {
      a.out = r.value(t);
    } else if (t == "--csv") {
      a.csv = r.value(t);
    } else {
      throw UsageError("unknown option '" + t + "'");
    }
  }
  if (a.exhibit.empty() == a.leader.empty())
    throw UsageError("give exactly one of --exhibit ID or --leader GROUP");
  if (a.out.empty()) a.out = a.exhibit.empty() ? "tour.png" : "field.png";
  if (a.csv.empty()) a.csv = fs::path(a.out).replace_extension(".csv");
  if (!a.leader.empty()) step_count(a.duration, a.dt);
  return a;
}

}  // namespace

void parse_fields_options(int argc, char** argv) {
  (void)parse(argc, argv);
}

int run_fields_command(int argc, char** argv) {
  FieldsArgs a;
  if (const int rc = parse_command_line("fields", kUsage, parse, argc, argv, a); rc >= 0) return rc;
  try {
    const Scene scene = a.scene_path.empty() ? builtin_museum() : load_scene(a.scene_path);
    if (!a.exhibit.empty()) {
      std::size_t index = scene.exhibits.size();
      for (std::size_t i = 0; i < scene.exhibits.size(); ++i)
        if (scene.exhibits[i].id == a.exhibit) index = i;
      if (index == scene.exhibits.size()) {
        std::string ids;
        for (const Exhibit& e : scene.exhibits) ids += (ids.empty() ? "" : ", ") + e.id;
        std::fprintf(stderr, "synmov fields: no exhibit '%s' in %s (exhibits: %s)\n",
                     a.exhibit.c_str(), scene.source.c_str(), ids.c_str());
        return 2;
      }
      const auto grid =
          std::make_shared<const sf::FloorGrid>(scene.plan, scene.exhibits, a.grid, scene.source);
      const sf::DistanceField f =
          sf::DistanceField::compute(grid, sf::exhibit_source(*grid, index), a.field);
      write_png(a.out, sf::render_field(f, a.size));
      std::printf("%s: field of '%s' (%s, %dx%d cells of %g m) -> %s\n", scene.source.c_str(),
                  a.exhibit.c_str(), std::string(sf::field_method_name(a.field.method)).c_str(),
                  grid->nx(), grid->ny(), grid->cell_size(), a.out.string().c_str());
      return 0;
    }
    const VisitorGroup* group = nullptr;
    for (const VisitorGroup& g : scene.groups)
      if (g.id == a.leader) group = &g;
    if (!group) {
      std::string ids;
      for (const VisitorGroup& g : scene.groups) ids += (ids.empty() ? "" : ", ") + g.id;
      std::fprintf(stderr, "synmov fields: no group '%s' in %s (groups: %s)\n", a.leader.c_str(),
                   scene.source.c_str(), ids.c_str());
      return 2;
    }
    // Minutes at small cells, inside fields/: say what is being done before it starts, show
    // each field done, and stop cleanly between fields on Ctrl-C (nothing is written before the
    // end, so a stop leaves nothing behind).
    std::fprintf(stderr,
                 "synmov fields: computing %zu exhibit fields at %g m cells, then %.0f s of tour "
                 "(Ctrl-C stops; nothing is written before the end)\n",
                 scene.exhibits.size(), a.grid.cell_size, a.duration);
    install_interrupt_handlers();
    Progress progress(true);
    struct Stopped {};
    std::optional<sf::MuseumFields> fields_or;
    try {
      fields_or.emplace(scene, a.grid, a.field, [&](std::size_t done, std::size_t total) {
        progress.update("synmov fields", double(done), double(total), "fields");
        if (interrupted()) throw Stopped{};
      });
    } catch (const Stopped&) {
      progress.finish();
      std::fprintf(stderr, "synmov fields: interrupted by signal %d; nothing written\n",
                   interrupted());
      return kExitInterruptedBase + interrupted();
    }
    progress.finish();
    const sf::MuseumFields& fields = *fields_or;
    const auto tour = sf::simulate_leader(fields, scene, *group, a.duration, a.dt);
    write_png(a.out, sf::render_tour(fields, tour, a.size));
    write_file_atomic(a.csv, sf::tour_csv(fields.grid(), tour));
    std::printf("%s: tour of '%s' (%zu samples, %.1f s) -> %s, %s\n", scene.source.c_str(),
                a.leader.c_str(), tour.size(), tour.back().t - tour.front().t,
                a.out.string().c_str(), a.csv.string().c_str());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "synmov fields: %s\n", e.what());
    return 1;
  }
}

}  // namespace synmov::apps
