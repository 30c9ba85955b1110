// PTZ cameras (world.h: command_camera, ptz_at, camera_at). A pose is a pure function of the
// scene's key-frames and the orders given, integrated frame by frame from the home pose, so the
// same orders give the same poses bit for bit whatever the order or times of the calls.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "synmov/base/detmath.h"

#include "synmov/world.h"

namespace synmov {

namespace {

// One order as the integrator reads it: its frame, then its place among orders (scene key-frames
// come before any client order of the same frame).
struct Order {
  int frame = 0;
  std::optional<double> pan, tilt, zoom;
};

// Moves `value` toward `target` by at most `step` (>= 0); lands exactly on it when closer.
double approach(double value, double target, double step) {
  if (std::abs(target - value) <= step) return target;
  return value + (target > value ? step : -step);
}

}  // namespace

struct World::Ptz {
  // Per PTZ camera (by index into Scene::cameras): its orders sorted by frame, stable (key-frames
  // first), and the last pose computed with its targets.
  struct Track {
    std::vector<Order> orders;
    int frame = -1;  ///< frame of `pose`; -1 = home, before frame 0
    PtzState pose, target;
    std::size_t next = 0;  ///< first order not applied yet
    /// Back to home before frame 0, the orders kept: the next ptz_at integrates from there.
    void rewind() {
      frame = -1;
      pose = target = PtzState{};
      next = 0;
    }
  };
  std::map<std::size_t, Track> tracks;
};

namespace {

std::size_t camera_index(const Scene& scene, std::string_view id) {
  for (std::size_t i = 0; i < scene.cameras.size(); ++i)
    if (scene.cameras[i].id == id) return i;
  throw Error("camera '" + std::string(id) + "': no such camera in scene " + scene.source);
}

}  // namespace

void World::command_camera(const CameraCommand& c) {
  const std::size_t index = camera_index(scene_, c.camera);
  const Camera& cam = scene_.cameras[index];
  if (!cam.ptz) throw Error("camera '" + c.camera + "': not a PTZ camera (no \"ptz\" section)");
  const PtzSpec& spec = *cam.ptz;
  if (c.frame < 0)
    throw Error("camera '" + c.camera + "': frame " + std::to_string(c.frame) + " is negative");
  if (!c.pan && !c.tilt && !c.zoom)
    throw Error("camera '" + c.camera + "': an order needs at least one of pan, tilt, zoom");
  const auto check = [&](const char* field, const std::optional<double>& v,
                         const std::array<double, 2>& lim) {
    if (!v) return;
    if (!std::isfinite(*v))
      throw Error("camera '" + c.camera + "': " + field + " is not a finite number");
    if (!(*v >= lim[0] && *v <= lim[1])) {
      char msg[200];
      std::snprintf(msg, sizeof msg, "%s %.9g is outside the camera's limits [%.9g, %.9g]", field,
                    *v, lim[0], lim[1]);
      throw Error("camera '" + c.camera + "': " + msg);
    }
  };
  check("pan", c.pan, spec.pan);
  check("tilt", c.tilt, spec.tilt);
  check("zoom", c.zoom, spec.zoom);
  ptz_at(c.camera, 0);  // makes the track with its key-frames
  Ptz::Track& t = ptz_->tracks.at(index);
  // After every order of the same or an earlier frame: upper_bound keeps call order.
  const auto at = std::upper_bound(t.orders.begin(), t.orders.end(), c.frame,
                                   [](int f, const Order& o) { return f < o.frame; });
  t.orders.insert(at, Order{c.frame, c.pan, c.tilt, c.zoom});
  if (c.frame <= t.frame) t.rewind();  // recompute from home
}

PtzState World::ptz_at(std::string_view id, int frame) {
  const std::size_t index = camera_index(scene_, id);
  const Camera& cam = scene_.cameras[index];
  if (!cam.ptz) throw Error("camera '" + std::string(id) + "': not a PTZ camera");
  if (frame < 0)
    throw Error("camera '" + std::string(id) + "': frame " + std::to_string(frame) +
                " is negative");
  if (!ptz_) ptz_ = std::make_shared<Ptz>();
  auto [it, made] = ptz_->tracks.try_emplace(index);
  Ptz::Track& t = it->second;
  if (made)
    for (const PtzKey& k : cam.ptz->script)
      t.orders.push_back(Order{k.frame, k.pan, k.tilt, k.zoom});
  if (frame < t.frame) t.rewind();
  const PtzSpec& spec = *cam.ptz;
  const double dt = 1.0 / scene_.fps;
  while (t.frame < frame) {
    ++t.frame;
    for (; t.next < t.orders.size() && t.orders[t.next].frame <= t.frame; ++t.next) {
      const Order& o = t.orders[t.next];
      if (o.pan) t.target.pan = *o.pan;
      if (o.tilt) t.target.tilt = *o.tilt;
      if (o.zoom) t.target.zoom = *o.zoom;
    }
    t.pose.pan = approach(t.pose.pan, t.target.pan, spec.pan_speed * dt);
    t.pose.tilt = approach(t.pose.tilt, t.target.tilt, spec.tilt_speed * dt);
    t.pose.zoom = approach(t.pose.zoom, t.target.zoom, spec.zoom_speed * dt);
  }
  return t.pose;
}

Camera World::camera_at(std::string_view id, int frame) {
  const Camera& home = scene_.cameras[camera_index(scene_, id)];
  if (!home.ptz) return home;
  const PtzState p = ptz_at(id, frame);
  if (p.pan == 0.0 && p.tilt == 0.0 && p.zoom == 1.0) return home;
  // Camera-to-world rotation W = Rz(pan) * W0 * Rx(tilt), W0 = R0^T: pan about world +z, tilt
  // about the camera's own x axis (x right, y down: a positive angle lifts the optical axis).
  const double cp = det::cos(p.pan), sp = det::sin(p.pan);
  const double ct = det::cos(p.tilt), st = det::sin(p.tilt);
  glm::dmat3 rz(1.0), rx(1.0);  // glm: m[column][row]
  rz[0][0] = cp, rz[0][1] = sp, rz[1][0] = -sp, rz[1][1] = cp;
  rx[1][1] = ct, rx[1][2] = st, rx[2][1] = -st, rx[2][2] = ct;
  Camera c = home;
  const glm::dvec3 centre = home.centre();
  const glm::dmat3 w = rz * glm::transpose(home.R) * rx;
  c.R = glm::transpose(w);
  c.t = -(c.R * centre);
  c.fx = home.fx * p.zoom;
  c.fy = home.fy * p.zoom;
  return c;
}

}  // namespace synmov
