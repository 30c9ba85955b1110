// python/: the synmov Python module, `import synmov` (docs/python.md). A thin layer over world/:
// scenes (lib/scene loader), the World at time t (world/), its frames' channels as numpy arrays
// that share the C++ frame's memory, OpenCV calibration, the people of a frame and the amodal
// masks. It adds no behaviour of its own: a frame rendered here is byte for byte the frame
// `synmov render` writes for the same scene, camera, frame, size and options.
//
// The GIL is released around every call that simulates or renders (World construction bakes
// light, people_at steps the crowd, render rasterizes); a per-World mutex then serializes the
// calls from several Python threads, since a World remembers its last simulated frame.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <variant>
#include <vector>

#include "docstrings.h"
#include "synmov/lib.h"
#include "synmov/raster.h"
#include "synmov/world.h"
#ifdef SYNMOV_PYTHON_HAVE_GL
#include "synmov/gl_backend.h"
#endif

namespace py = pybind11;

namespace synmov::python {
namespace {

/// t * fps may miss an integer by this much and still name that frame, frames. Rounding of a
/// time written in decimal (t = 0.12 at 25 fps gives 3.0000000000000004) is ~1e-15 frames;
/// 1e-6 frames (40 ns at 25 fps) is far above that and far below any time a user means.
constexpr double kFrameTolerance = 1e-6;

// The exception types synmov.Error and synmov.SceneError. Created once at import and owned by
// the module (a reference is also kept here for the translator); never freed, as the module
// itself is never unloaded.
PyObject* g_error = nullptr;
PyObject* g_scene_error = nullptr;

/// Every class and function is shown as synmov.X, the name users import it by (the extension
/// itself is synmov._synmov). Set before any method is defined, so signatures say synmov.X too.
template <class C>
C& public_name(C& cls) {
  cls.attr("__module__") = "synmov";
  return cls;
}

// ---------------------------------------------------------------- channels

struct ChannelName {
  ChannelMask bit;
  const char* name;
};
constexpr ChannelName kChannelNames[] = {
    {kChannelRgb, "rgb"},       {kChannelDepth, "depth"},   {kChannelInstance, "instance"},
    {kChannelObject, "object"}, {kChannelShadow, "shadow"}, {kChannelLabels, "labels"}};

/// "rgb,depth", "all" or ["rgb", "depth"] -> mask; ValueError on an unknown or empty list.
ChannelMask channel_mask(const std::variant<std::string, std::vector<std::string>>& channels) {
  std::string list;
  if (const auto* s = std::get_if<std::string>(&channels)) {
    list = *s;
  } else {
    for (const std::string& c : std::get<std::vector<std::string>>(channels)) {
      if (c.find(',') != std::string::npos)
        throw py::value_error("channels: '" + c + "' is not one channel name");
      list += (list.empty() ? "" : ",") + c;
    }
  }
  if (list.empty())
    throw py::value_error("channels: empty; name at least one of " +
                          std::string(doc::kChannelList));
  try {
    return parse_channels(list);
  } catch (const Error& e) {
    throw py::value_error(std::string("channels: ") + e.what());
  }
}

std::vector<std::string> channel_names(ChannelMask mask) {
  std::vector<std::string> out;
  for (const ChannelName& c : kChannelNames)
    if (mask & c.bit) out.push_back(c.name);
  return out;
}

// ---------------------------------------------------------------- time

/// The shortest of %.15g .. %.17g that reads back as `v` (4.001, not 4.0010000000000003), as
/// Python's repr writes floats.
std::string number(double v) {
  char buf[40];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

/// The frame index that t (seconds) or frame names; exactly one of them is given.
int frame_index(std::optional<double> t, std::optional<long long> frame, double fps,
                const char* what) {
  if (t.has_value() == frame.has_value())
    throw py::type_error(std::string(what) + (t ? ": give t (seconds) or frame (index), not both"
                                                : ": give t= (seconds) or frame= (index)"));
  const long long max_frame = (long long)std::floor(kMaxSceneSeconds * fps);
  if (frame) {
    if (*frame < 0 || *frame > max_frame)
      throw py::value_error(std::string(what) + ": frame = " + std::to_string(*frame) +
                            " is outside 0 .. " + std::to_string(max_frame) + " (1e6 s at " +
                            number(fps) + " fps)");
    return int(*frame);
  }
  const double f = *t * fps;
  if (!std::isfinite(*t) || *t < 0 || f > double(max_frame))
    throw py::value_error(std::string(what) + ": t = " + number(*t) +
                          " s is outside 0 .. 1e6 s of scene time (fps = " + number(fps) + ")");
  const double n = std::round(f);
  if (std::abs(f - n) > kFrameTolerance)
    throw py::value_error(std::string(what) + ": t = " + number(*t) + " s is not a frame time at " +
                          number(fps) + " fps: t * fps = " + number(f) +
                          " is not an integer (within 1e-6); frame f shows t = f / fps");
  return int(n);
}

// ---------------------------------------------------------------- arrays

/// A read-only float64 array of `n` values with `shape`.
py::array_t<double> frozen(std::vector<py::ssize_t> shape, const double* values) {
  py::array_t<double> a(shape);
  std::copy(values, values + a.size(), a.mutable_data());
  a.attr("flags").attr("writeable") = false;
  return a;
}

/// A numpy view of `img`'s pixels, kept alive by `owner` (the capsule that owns the frame's
/// buffers): HxW for one channel, HxWxC otherwise, C order, no copy.
template <class T>
py::array view(Image<T>& img, const py::capsule& owner) {
  std::vector<py::ssize_t> shape{img.height, img.width};
  if (img.channels != 1) shape.push_back(img.channels);
  return py::array_t<T>(shape, img.pixels.data(), owner);
}

/// A numpy array that owns `img` (moved into a capsule).
template <class T>
py::array owned(Image<T>&& img) {
  auto* heap = new Image<T>(std::move(img));
  py::capsule owner(heap, [](void* p) { delete static_cast<Image<T>*>(p); });
  return view(*heap, owner);
}

// ---------------------------------------------------------------- calibration

/// A camera's calibration in OpenCV's conventions, numpy arrays made once (read-only).
struct Calibration {
  Camera camera;
  py::array_t<double> K, R, t, rvec, dist;

  explicit Calibration(const Camera& c) : camera(c) {
    const double k[9] = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
    double r[9];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r[i * 3 + j] = c.R[j][i];  // glm is column-major: R[col][row]
    const double tv[3] = {c.t.x, c.t.y, c.t.z};
    const glm::dvec3 rv = rodrigues_vector(c.R);
    const double rvv[3] = {rv.x, rv.y, rv.z};
    K = frozen({3, 3}, k);
    R = frozen({3, 3}, r);
    t = frozen({3}, tv);
    rvec = frozen({3}, rvv);
    dist = frozen({5}, c.distortion.data());
  }

  /// Camera::project of each row of an Nx3 array of world points, Nx2 pixels.
  py::array_t<double> project(
      const py::array_t<double, py::array::c_style | py::array::forcecast>& points) const {
    if (points.ndim() != 2 || points.shape(1) != 3)
      throw py::value_error("project: points must be an N x 3 array of world points (metres)");
    const py::ssize_t n = points.shape(0);
    py::array_t<double> out(std::vector<py::ssize_t>{n, 2});
    const double* p = points.data();
    double* o = out.mutable_data();
    for (py::ssize_t i = 0; i < n; ++i) {
      const glm::dvec3 w(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
      if (!(camera.to_camera(w).z > 0))
        throw py::value_error("project: point " + std::to_string(i) + " (" + number(w.x) + ", " +
                              number(w.y) + ", " + number(w.z) + ") is not in front of camera '" +
                              camera.id + "'");
      const glm::dvec2 uv = camera.project(w);
      o[2 * i] = uv.x;
      o[2 * i + 1] = uv.y;
    }
    return out;
  }
};

const Camera& find_camera(const Scene& scene, const std::string& id) {
  if (const Camera* c = scene.find_camera(id)) return *c;
  std::string ids;
  for (const Camera& c : scene.cameras) ids += (ids.empty() ? "'" : ", '") + c.id + "'";
  throw py::value_error("scene " + scene.source + " has no camera '" + id +
                        "' (cameras: " + (ids.empty() ? "none" : ids) + ")");
}

/// The camera `id` of `scene`, resized to `size` = (width, height) when given.
Camera sized_camera(const Scene& scene, const std::string& id,
                    const std::optional<std::pair<int, int>>& size) {
  Camera c = find_camera(scene, id);
  if (size) {
    const auto [w, h] = *size;
    if (w < 1 || h < 1 || w > kMaxImageSide || h > kMaxImageSide)
      throw py::value_error("size: (" + std::to_string(w) + ", " + std::to_string(h) +
                            ") is outside 1 .. " + std::to_string(kMaxImageSide) +
                            " pixels per side; give (width, height)");
    c = c.resized(w, h);
  }
  return c;
}

// ---------------------------------------------------------------- frames

/// One rendered frame: its channels as numpy views into the C++ FrameBuffers (owned by one
/// capsule that every array holds, so arrays outlive the Frame), its calibration and people.
struct Frame {
  int frame = 0;
  double time = 0.0;
  ChannelMask channels = 0;
  py::object calibration;
  std::vector<PersonState> people;
  py::object rgb, depth, instance, object, shadow, shadow_instance, labels;

  /// `array`, the channel `channel`'s attribute `name`; AttributeError when not rendered.
  py::object get(const py::object& array, ChannelMask bit, const char* name,
                 const char* channel) const {
    if (!(channels & bit))
      throw py::attribute_error(
          std::string("frame.") + name + ": channel '" + channel +
          "' was not rendered; ask for it: world.render(..., channels=[..., '" + channel + "'])");
    return array;
  }
};

Frame make_frame(FrameBuffers&& buffers, FrameContent&& content, const Camera& camera,
                 ChannelMask channels) {
  auto* heap = new FrameBuffers(std::move(buffers));
  py::capsule owner(heap, [](void* p) { delete static_cast<FrameBuffers*>(p); });
  Frame f;
  f.frame = content.frame;
  f.time = content.time;
  f.channels = channels;
  f.calibration = py::cast(Calibration(camera));
  f.people = std::move(content.people);
  if (channels & kChannelRgb) f.rgb = view(heap->rgb, owner);
  if (channels & kChannelDepth) f.depth = view(heap->depth, owner);
  if (channels & kChannelInstance) f.instance = view(heap->instance, owner);
  if (channels & kChannelObject) f.object = view(heap->object, owner);
  if (channels & kChannelShadow) {
    f.shadow = view(heap->shadow, owner);
    f.shadow_instance = view(heap->shadow_instance, owner);
  }
  if (channels & kChannelLabels) f.labels = view(heap->labels, owner);
  return f;
}

// ---------------------------------------------------------------- world

std::unique_ptr<Renderer> make_renderer(const std::string& backend, int threads) {
  if (backend == "software") return make_software_renderer();
#ifdef SYNMOV_PYTHON_HAVE_GL
  if (backend == "gl") return make_gl_renderer(threads);
  throw py::value_error("backend: unknown backend '" + backend + "' (software, gl)");
#else
  (void)threads;
  throw py::value_error("backend: unknown backend '" + backend +
                        "' (this build has software only; gl needs SYNMOV_WITH_GL)");
#endif
}

/// A World with its renderer and the lock that serializes calls from Python threads.
struct PyWorld {
  std::unique_ptr<World> world;
  std::unique_ptr<Renderer> renderer;
  int threads = 1;
  std::string backend;
  std::mutex mutex;
};

std::unique_ptr<PyWorld> make_world(const Scene& scene, std::optional<int> threads,
                                    double texel_size, const std::string& bake_cache, bool cull,
                                    bool people, const std::string& backend) {
  auto w = std::make_unique<PyWorld>();
  w->threads = threads ? *threads : int(std::max(1u, std::thread::hardware_concurrency()));
  if (w->threads < 1 || w->threads > 256)
    throw py::value_error("threads: " + std::to_string(w->threads) + " is outside 1 .. 256");
  if (!(texel_size == 0.0 || (texel_size >= 0.01 && texel_size <= 10.0)))
    throw py::value_error("texel_size: expected 0 (no bake) or metres in [0.01, 10], got " +
                          number(texel_size));
  w->backend = backend;
  w->renderer = make_renderer(backend, w->threads);
  WorldOptions wo;
  wo.threads = w->threads;
  wo.texel_size = texel_size;
  wo.bake_cache = bake_cache;
  wo.cull = cull;
  wo.people = people;
  py::gil_scoped_release nogil;
  w->world = std::make_unique<World>(scene, wo);
  return w;
}

Frame render(
    PyWorld& self, const std::string& camera_id, std::optional<double> t,
    std::optional<long long> frame,
    const std::variant<std::string, std::vector<std::string>>& channels,
    const std::optional<std::pair<int, int>>& size, bool label_band,
    const std::optional<std::array<int, 4>>& roi,
    const std::optional<py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>>&
        roi_mask) {
  const Scene& scene = self.world->scene();
  const int f = frame_index(t, frame, scene.fps, "render");
  const Camera camera = sized_camera(scene, camera_id, size);
  RenderOptions opts;
  opts.channels = channel_mask(channels);
  opts.threads = self.threads;
  opts.label_boundary_band = label_band;
  Image<std::uint8_t> mask;
  if ((roi || roi_mask || label_band) && !(opts.channels & kChannelLabels))
    throw py::value_error(
        "label_band, roi and roi_mask shape the labels channel: add 'labels' to channels");
  if (roi && roi_mask) throw py::value_error("roi and roi_mask: give one region, not both");
  if (roi) {
    const auto& r = *roi;
    if (r[0] < 0 || r[1] < 0 || r[2] <= r[0] || r[3] <= r[1] || r[2] > camera.width ||
        r[3] > camera.height)
      throw py::value_error(
          "roi: (x0, y0, x1, y1) must satisfy 0 <= x0 < x1 <= " + std::to_string(camera.width) +
          " and 0 <= y0 < y1 <= " + std::to_string(camera.height));
    opts.roi_rect = r;
  }
  if (roi_mask) {
    const auto& m = *roi_mask;
    if (m.ndim() != 2 || m.shape(0) != camera.height || m.shape(1) != camera.width)
      throw py::value_error("roi_mask: expected a uint8 array of shape (" +
                            std::to_string(camera.height) + ", " + std::to_string(camera.width) +
                            "), the frame's (height, width)");
    mask = Image<std::uint8_t>(camera.width, camera.height, 1);
    std::copy(m.data(), m.data() + m.size(), mask.pixels.begin());
    opts.roi_mask = &mask;
  }
  FrameContent content;
  FrameBuffers buffers;
  {
    py::gil_scoped_release nogil;
    std::lock_guard lock(self.mutex);
    content = self.world->people_at(f);
    buffers = self.world->render(*self.renderer, content, camera, opts);
  }
  return make_frame(std::move(buffers), std::move(content), camera, opts.channels);
}

std::vector<PersonState> people(PyWorld& self, std::optional<double> t,
                                std::optional<long long> frame) {
  const int f = frame_index(t, frame, self.world->scene().fps, "people");
  py::gil_scoped_release nogil;
  std::lock_guard lock(self.mutex);
  return self.world->people_at(f).people;
}

/// One AmodalMask with its mask as a numpy array.
struct PyAmodalMask {
  std::uint16_t id = 0;
  int x0 = 0, y0 = 0;
  std::uint64_t pixels = 0;
  std::array<double, 4> box{0, 0, 0, 0};
  py::object mask;
};

std::vector<PyAmodalMask> amodal_masks(PyWorld& self, const std::string& camera_id,
                                       std::optional<double> t, std::optional<long long> frame,
                                       const std::optional<std::pair<int, int>>& size) {
  const int f = frame_index(t, frame, self.world->scene().fps, "amodal_masks");
  const Camera camera = sized_camera(self.world->scene(), camera_id, size);
  std::vector<AmodalMask> masks;
  {
    py::gil_scoped_release nogil;
    std::lock_guard lock(self.mutex);
    const FrameContent content = self.world->people_at(f);
    masks = self.world->amodal_masks(*self.renderer, content, camera, self.threads);
  }
  std::vector<PyAmodalMask> out;
  for (AmodalMask& m : masks)
    out.push_back({m.id, m.x0, m.y0, m.pixels, m.box, owned(std::move(m.mask))});
  return out;
}

std::string role_name(PersonRole r) {
  return r == PersonRole::Visitor ? "visitor" : "placed";
}

// ---------------------------------------------------------------- errors

void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const SceneError& e) {
    py::object err =
        py::reinterpret_steal<py::object>(PyObject_CallFunction(g_scene_error, "s", e.what()));
    if (!err) return;  // the call set a Python error of its own (out of memory)
    err.attr("file") = e.file();
    err.attr("json_path") = e.json_path();
    err.attr("reason") = e.reason();
    PyErr_SetObject(g_scene_error, err.ptr());
  } catch (const Error& e) {
    PyErr_SetString(g_error, e.what());
  }
}

}  // namespace

void define_module(py::module_& m) {
  m.doc() = doc::kModule;
  m.attr("__version__") = SYNMOV_VERSION;
  m.attr("CHANNELS") = py::make_tuple("rgb", "depth", "instance", "object", "shadow", "labels");

  g_error = PyErr_NewExceptionWithDoc("synmov.Error", doc::kError, PyExc_RuntimeError, nullptr);
  if (!g_error) throw py::error_already_set();
  py::tuple bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError));
  g_scene_error =
      PyErr_NewExceptionWithDoc("synmov.SceneError", doc::kSceneError, bases.ptr(), nullptr);
  if (!g_scene_error) throw py::error_already_set();
  // The module holds the references the translator uses (never released: see g_error).
  m.attr("Error") = py::handle(g_error);
  m.attr("SceneError") = py::handle(g_scene_error);
  Py_INCREF(g_error);
  Py_INCREF(g_scene_error);
  py::register_exception_translator(translate);

  py::class_<Calibration> calibration(m, "Calibration", doc::kCalibration);
  public_name(calibration)
      .def_property_readonly(
          "camera_id", [](const Calibration& c) { return c.camera.id; }, "The camera's id.")
      .def_property_readonly(
          "width", [](const Calibration& c) { return c.camera.width; }, "Image width, pixels.")
      .def_property_readonly(
          "height", [](const Calibration& c) { return c.camera.height; }, "Image height, pixels.")
      .def_readonly("K", &Calibration::K, doc::kCalibrationK)
      .def_readonly("R", &Calibration::R, doc::kCalibrationR)
      .def_readonly("t", &Calibration::t, doc::kCalibrationT)
      .def_readonly("rvec", &Calibration::rvec, doc::kCalibrationRvec)
      .def_readonly("dist", &Calibration::dist, doc::kCalibrationDist)
      .def_property_readonly(
          "centre",
          [](const Calibration& c) {
            const glm::dvec3 o = c.camera.centre();
            const double v[3] = {o.x, o.y, o.z};
            return frozen({3}, v);
          },
          "The camera centre in world coordinates, metres: -R.T @ t (3,).")
      .def_property_readonly(
          "near", [](const Calibration& c) { return c.camera.near; },
          "Near plane distance along the optical axis, metres: nothing nearer is drawn.")
      .def("project", &Calibration::project, py::arg("points"), doc::kCalibrationProject)
      .def("__repr__", [](const Calibration& c) {
        return "<synmov.Calibration '" + c.camera.id + "' " + std::to_string(c.camera.width) + "x" +
               std::to_string(c.camera.height) + " fx=" + number(c.camera.fx) + ">";
      });

  py::class_<PersonState> person(m, "Person", doc::kPerson);
  public_name(person)
      .def_readonly("id", &PersonState::id,
                    "Person id, >= 1: their pixels' value in frame.instance and "
                    "frame.shadow_instance; stable for the whole sequence.")
      .def_property_readonly(
          "role", [](const PersonState& p) { return role_name(p.role); },
          "'visitor' (a member of a visitor group, simulated by the crowd) or 'placed' (placed "
          "by the scene file, standing, walking or patrolling a route on the floor plan).")
      .def_readonly("group", &PersonState::group,
                    "Visitors: index of their group in the scene's groups; placed people: -1.")
      .def_readonly("placement", &PersonState::placement,
                    "Placed people: index into the scene's people; visitors: -1.")
      .def_property_readonly(
          "position",
          [](const PersonState& p) { return py::make_tuple(p.position.x, p.position.y); },
          "(x, y): the floor point under the person's centre, world metres (z = 0); "
          "cv2.projectPoints of (x, y, 0) is where their feet touch the floor in the image.")
      .def_property_readonly(
          "velocity",
          [](const PersonState& p) { return py::make_tuple(p.velocity.x, p.velocity.y); },
          "(vx, vy): metres per second, world frame.")
      .def_readonly("heading", &PersonState::heading, "Radians about +z, 0 = facing +x.")
      .def_readonly("anim", &PersonState::anim,
                    "Animation class ('idle', 'walk', ...); '' when not animated.")
      .def("__repr__", [](const PersonState& p) {
        return "<synmov.Person " + std::to_string(p.id) + " " + role_name(p.role) + " at (" +
               number(p.position.x) + ", " + number(p.position.y) + ")>";
      });

  py::class_<Scene> scene(m, "Scene", doc::kScene);
  public_name(scene)
      .def_readonly("name", &Scene::name, "The scene's name.")
      .def_readonly("source", &Scene::source,
                    "The file it was loaded from, '<built-in museum>', or the source name given "
                    "to scene_from_json.")
      .def_readonly("fps", &Scene::fps, "Frames per second: frame f shows t = f / fps seconds.")
      .def_readonly("seed", &Scene::seed, "The seed every random stream of the scene derives from.")
      .def_property_readonly(
          "camera_ids",
          [](const Scene& s) {
            std::vector<std::string> ids;
            for (const Camera& c : s.cameras) ids.push_back(c.id);
            return ids;
          },
          "The ids of the scene's cameras, in scene order.")
      .def(
          "calibration",
          [](const Scene& s, const std::string& camera_id,
             const std::optional<std::pair<int, int>>& size) {
            return Calibration(sized_camera(s, camera_id, size));
          },
          py::arg("camera_id"), py::arg("size") = py::none(),
          "The calibration of camera `camera_id` at its own size or at size = (width, height) "
          "(intrinsics scaled to keep the field of view). ValueError for an unknown camera.")
      .def_property_readonly(
          "person_count",
          [](const Scene& s) {
            long long n = (long long)s.people.size();
            for (const VisitorGroup& g : s.groups) n += g.size;
            return n;
          },
          "Visitors (the sum of the group sizes) plus placed people: the largest person id.")
      .def("__repr__", [](const Scene& s) {
        return "<synmov.Scene '" + s.name + "' from " + s.source + ", " +
               std::to_string(s.cameras.size()) + " cameras, " + number(s.fps) + " fps>";
      });

  m.def(
      "builtin_museum", [] { return builtin_museum(); }, doc::kBuiltinMuseum);
  m.def(
      "load_scene",
      [](const std::filesystem::path& path) {
        py::gil_scoped_release nogil;
        return load_scene(path);
      },
      py::arg("path"), doc::kLoadScene);
  m.def(
      "scene_from_json",
      [](const std::string& text, const std::string& source_name) {
        py::gil_scoped_release nogil;
        return parse_scene(text, source_name);
      },
      py::arg("text"), py::arg("source_name") = "<json text>", doc::kSceneFromJson);

  py::class_<Frame> frame(m, "Frame", doc::kFrame);
  public_name(frame)
      .def_readonly("frame", &Frame::frame, "Frame index, >= 0.")
      .def_readonly("time", &Frame::time, "Seconds: frame / fps.")
      .def_readonly("calibration", &Frame::calibration,
                    "The calibration of the camera as rendered (at the size asked for).")
      .def_readonly("people", &Frame::people, doc::kFramePeople)
      .def_property_readonly(
          "channels", [](const Frame& f) { return channel_names(f.channels); },
          "The channels rendered, in the order of synmov.CHANNELS.")
      .def_property_readonly(
          "camera_id", [](const Frame& f) { return f.calibration.attr("camera_id"); },
          "The id of the camera rendered.")
      .def_property_readonly(
          "rgb", [](const Frame& f) { return f.get(f.rgb, kChannelRgb, "rgb", "rgb"); }, doc::kRgb)
      .def_property_readonly(
          "depth", [](const Frame& f) { return f.get(f.depth, kChannelDepth, "depth", "depth"); },
          doc::kDepth)
      .def_property_readonly(
          "instance",
          [](const Frame& f) {
            return f.get(f.instance, kChannelInstance, "instance", "instance");
          },
          doc::kInstance)
      .def_property_readonly(
          "object",
          [](const Frame& f) { return f.get(f.object, kChannelObject, "object", "object"); },
          doc::kObject)
      .def_property_readonly(
          "shadow",
          [](const Frame& f) { return f.get(f.shadow, kChannelShadow, "shadow", "shadow"); },
          doc::kShadow)
      .def_property_readonly(
          "shadow_instance",
          [](const Frame& f) {
            return f.get(f.shadow_instance, kChannelShadow, "shadow_instance", "shadow");
          },
          doc::kShadowInstance)
      .def_property_readonly(
          "labels",
          [](const Frame& f) { return f.get(f.labels, kChannelLabels, "labels", "labels"); },
          doc::kLabels)
      .def(
          "radial_depth",
          [](const Frame& f) {
            const py::object d = f.get(f.depth, kChannelDepth, "depth", "depth");
            const auto arr = py::array_t<float, py::array::c_style>::ensure(d);
            const Calibration& c = f.calibration.cast<const Calibration&>();
            Image<float> planar(c.camera.width, c.camera.height, 1);
            std::copy(arr.data(), arr.data() + arr.size(), planar.pixels.begin());
            return owned(radial_depth(planar, c.camera));
          },
          doc::kRadialDepth)
      .def("__repr__", [](const Frame& f) {
        std::string ch;
        for (const std::string& c : channel_names(f.channels)) ch += (ch.empty() ? "" : ",") + c;
        const Calibration& c = f.calibration.cast<const Calibration&>();
        return "<synmov.Frame '" + c.camera.id + "' frame " + std::to_string(f.frame) +
               " (t = " + number(f.time) + " s) " + std::to_string(c.camera.width) + "x" +
               std::to_string(c.camera.height) + " [" + ch + "], " +
               std::to_string(f.people.size()) + " people>";
      });

  py::class_<PyAmodalMask> amodal(m, "AmodalMask", doc::kAmodalMask);
  public_name(amodal)
      .def_readonly("id", &PyAmodalMask::id, "Person id.")
      .def_readonly("x0", &PyAmodalMask::x0, "Image column of mask[0, 0].")
      .def_readonly("y0", &PyAmodalMask::y0, "Image row of mask[0, 0].")
      .def_readonly("pixels", &PyAmodalMask::pixels, "Covered pixels, >= 1.")
      .def_property_readonly(
          "box",
          [](const PyAmodalMask& a) {
            return py::make_tuple(a.box[0], a.box[1], a.box[2], a.box[3]);
          },
          "(x0, y0, x1, y1): the silhouette's box unclipped by the image, pixel edges.")
      .def_readonly("mask", &PyAmodalMask::mask,
                    "uint8 (h, w): 1 = covered, 0 = not; the tight box of the covered pixels, "
                    "so image[y0:y0+h, x0:x0+w] is where it lies.")
      .def("__repr__", [](const PyAmodalMask& a) {
        return "<synmov.AmodalMask person " + std::to_string(a.id) + ", " +
               std::to_string(a.pixels) + " px>";
      });

  py::class_<PyWorld> world(m, "World", doc::kWorld);
  public_name(world)
      .def(py::init(&make_world), py::arg("scene"), py::kw_only(), py::arg("threads") = py::none(),
           py::arg("texel_size") = 0.25, py::arg("bake_cache") = "default", py::arg("cull") = true,
           py::arg("people") = true, py::arg("backend") = "software", doc::kWorldInit)
      .def("render", &render, py::arg("camera_id"), py::kw_only(), py::arg("t") = py::none(),
           py::arg("frame") = py::none(),
           py::arg("channels") = std::vector<std::string>{"rgb", "depth", "instance"},
           py::arg("size") = py::none(), py::arg("label_band") = false, py::arg("roi") = py::none(),
           py::arg("roi_mask") = py::none(), doc::kRender)
      .def("people", &people, py::kw_only(), py::arg("t") = py::none(),
           py::arg("frame") = py::none(), doc::kPeople)
      .def("amodal_masks", &amodal_masks, py::arg("camera_id"), py::kw_only(),
           py::arg("t") = py::none(), py::arg("frame") = py::none(), py::arg("size") = py::none(),
           doc::kAmodalMasks)
      .def(
          "calibration",
          [](const PyWorld& w, const std::string& camera_id,
             const std::optional<std::pair<int, int>>& size) {
            return Calibration(sized_camera(w.world->scene(), camera_id, size));
          },
          py::arg("camera_id"), py::arg("size") = py::none(),
          "Scene.calibration of this World's scene.")
      .def_property_readonly(
          "scene", [](const PyWorld& w) { return w.world->scene(); },
          "A copy of the scene this World renders.")
      .def_property_readonly(
          "fps", [](const PyWorld& w) { return w.world->scene().fps; },
          "Frames per second of the scene.")
      .def_property_readonly(
          "camera_ids",
          [](const PyWorld& w) {
            std::vector<std::string> ids;
            for (const Camera& c : w.world->scene().cameras) ids.push_back(c.id);
            return ids;
          },
          "The ids of the scene's cameras.")
      .def_readonly("threads", &PyWorld::threads, "Worker threads of the crowd, bake and render.")
      .def_readonly("backend", &PyWorld::backend, "The renderer: 'software' or 'gl'.")
      .def_property_readonly(
          "objects", [](const PyWorld& w) { return w.world->statics().object_names; },
          "Static object id (the value in frame.object) -> name, e.g. 'room/r1/floor'.")
      .def_property_readonly(
          "light_baked", [](const PyWorld& w) { return w.world->light_baked(); },
          "True when static light is baked (texel_size > 0 and a build with Embree).")
      .def_property_readonly(
          "visitor_groups_simulated",
          [](const PyWorld& w) { return w.world->visitor_groups_simulated(); },
          "False when the scene has visitor groups this build cannot simulate (no crowd/).")
      .def("__repr__", [](const PyWorld& w) {
        return "<synmov.World of '" + w.world->scene().name + "', " + std::to_string(w.threads) +
               " threads, " + w.backend + ">";
      });
}

}  // namespace synmov::python

PYBIND11_MODULE(_synmov, m) {
  synmov::python::define_module(m);
}
