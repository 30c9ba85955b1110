// synmov scene: the OpenCV pinhole camera and its clip-space mapping.
//
// Frames and units (see docs/frames.md):
//  - World: right-handed, z up, metres, floor at z = 0.
//  - Camera: OpenCV pinhole. Camera frame x right, y down, z forward (optical axis).
//    X_cam = R * X_world + t. Pixel (u, v) = (fx * x / z + cx, fy * y / z + cy) for a camera
//    without distortion (OpenCV's lens model otherwise: Camera::project, docs/lens.md); the
//    centre of the top-left pixel is (0, 0). Images are stored row 0 = top.
//  - Clip space describes the pinhole part only; a distorted camera is rendered through an
//    intermediate pinhole camera and remapped (docs/lens.md).
//  - Clip space (what the backends rasterize): OpenGL clip coordinates with the depth range
//    [0, 1] (glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE)) and the far plane at infinity:
//      x_c = (2 fx / W) x + (2 (cx + 0.5) / W - 1) z
//      y_c = -(2 fy / H) y + (1 - 2 (cy + 0.5) / H) z
//      z_c = z - near,  w_c = z
//    so window x = u + 0.5, window y (GL, y up) = H - (v + 0.5), window depth = 1 - near / z.
//  - Colours: linear RGB in [0, inf) for albedo and light intensities; images are 8-bit sRGB.
#pragma once

#include <array>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

namespace synmov {

/// Largest image side, pixels: the one limit of a camera's width and height in a scene file,
/// of the command line's --size, and of both render backends. It is the software rasterizer's
/// fixed-point bound (8 sub-pixel bits: snapped coordinates below 2^21, so edge steps fit 32
/// bits and edge constants 64 bits; docs/rasterization.md); llvmpipe would take 16384.
inline constexpr int kMaxImageSide = 8192;

/// Camera::undistort stops when the forward model (Camera::distort) maps its answer to within
/// this of the pixel asked for, in both coordinates, pixels. Far below what nearest sampling
/// (half a pixel) or a calibration tool can see, far above double rounding at 8192 pixels.
inline constexpr double kUndistortTolerancePx = 1e-6;
/// The lens model is checked and inverted for rays up to this normalized undistorted radius
/// (x/z, y/z) = tan of the angle off the optical axis: 10 is 84.3 degrees. A camera whose image
/// needs wider rays is an impossible camera (a pinhole image cannot hold them anyway).
inline constexpr double kMaxLensRadius = 10.0;

/// One scripted key-frame of a PTZ camera: from frame `frame` on, the camera turns toward these
/// targets at its maximum speeds (an axis not given keeps its target).
struct PtzKey {
  int frame = 0;               ///< >= 0; keys are strictly increasing in frame
  std::optional<double> pan;   ///< radians, within PtzSpec::pan
  std::optional<double> tilt;  ///< radians, within PtzSpec::tilt
  std::optional<double> zoom;  ///< focal-length factor, within PtzSpec::zoom
};

/// A pan-tilt-zoom head on a camera (scene file: a camera's "ptz" section, docs/scene-format.md;
/// motion: World::camera_at, world.h). The camera's own R, t, K are its home pose: pan 0, tilt 0,
/// zoom 1, which must lie inside the limits. Pan turns about world +z through the camera centre
/// (positive: counter-clockwise seen from above), tilt about the panned camera's x axis
/// (positive: up), zoom multiplies fx and fy (principal point fixed).
struct PtzSpec {
  std::array<double, 2> pan{0.0, 0.0};   ///< [min, max] radians, min <= 0 <= max
  std::array<double, 2> tilt{0.0, 0.0};  ///< [min, max] radians, within (-pi/2, pi/2)
  std::array<double, 2> zoom{1.0, 1.0};  ///< [min, max] factor, 0 < min <= 1 <= max
  double pan_speed = 0.0;                ///< radians per second, >= 0
  double tilt_speed = 0.0;               ///< radians per second, >= 0
  double zoom_speed = 0.0;               ///< zoom factor units per second, >= 0
  std::vector<PtzKey> script;            ///< scripted key-frames (may be empty)
};

/// A camera in the OpenCV pinhole convention (see the top of this file) with OpenCV's lens
/// model (k1 k2 p1 p2 k3, docs/lens.md): `synmov render` applies it to the pixels, so a world
/// point lands where cv2.projectPoints with K, R, t and `distortion` puts it.
struct Camera {
  std::string id;
  int width = 640, height = 480;       ///< pixels, in [1, kMaxImageSide]
  double fx = 500, fy = 500;           ///< focal lengths in pixels, > 0
  double cx = 319.5, cy = 239.5;       ///< principal point in pixels
  glm::dmat3 R{1.0};                   ///< world-to-camera rotation (orthonormal, det +1)
  glm::dvec3 t{0.0};                   ///< world-to-camera translation, metres
  double near = 0.05;                  ///< near plane distance along the optical axis, metres, > 0
  std::array<double, 5> distortion{};  ///< OpenCV k1 k2 p1 p2 k3 (docs/lens.md); all 0: pinhole
  /// A PTZ head (issue 17), none for a fixed camera. R, t, K above are its home pose.
  std::optional<PtzSpec> ptz;

  /// Camera centre in world coordinates, metres.
  glm::dvec3 centre() const;
  /// Same view at another resolution: K scaled so the field of view is unchanged.
  Camera resized(int new_width, int new_height) const;
  /// Sets R and t to look from `eye` at `target` (world metres, +z up): the camera's x is
  /// right, y image-down, z forward. Throws Error when target is within kLookAtMinDistance of
  /// eye or the view is within kLookAtMinSine of straight up or down (no "right").
  void look_at(const glm::dvec3& eye, const glm::dvec3& target);
  /// World point to camera frame.
  glm::dvec3 to_camera(const glm::dvec3& world) const { return R * world + t; }
  /// Pixel coordinates (x right, y down, pixel centres at integers) of a world point in front
  /// of the camera (camera-frame z > 0), mapped exactly as cv2.projectPoints maps it with this
  /// camera's K, R, t and OpenCV distortion (k1, k2, p1, p2, k3).
  glm::dvec2 project(const glm::dvec3& world) const;
  /// The ray of a pixel: normalised image coordinates (x, y) such that every camera-frame point
  /// (x z, y z, z), z > 0, is seen at `pixel` (the inverse of project, through the lens).
  glm::dvec2 normalised_ray(const glm::dvec2& pixel) const;

  // The lens (docs/lens.md). "Normalized" coordinates are the undistorted (x/z, y/z) of a
  // camera-frame point: the ray (x, y, 1). Pixels are x right, y down, centres at integers.

  /// True when any distortion coefficient is non-zero.
  bool has_distortion() const;
  /// The forward model: pixel of normalized undistorted coordinates `xy` (project is this of
  /// (x/z, y/z)).
  glm::dvec2 distort(const glm::dvec2& xy) const;
  /// d pixel / d xy of distort at `xy`, pixels per normalized unit (glm: J[col][row]).
  glm::dmat2 distort_jacobian(const glm::dvec2& xy) const;
  /// The smallest normalized radius r > 0 at which the radial function
  /// r (1 + k1 r^2 + k2 r^4 + k3 r^6) stops increasing (its derivative is 0): where the lens
  /// folds. kMaxLensRadius when it does not fold below that radius.
  double lens_radius_limit() const;
  /// The inverse of distort, like cv::undistortPoints but converged: the normalized xy with
  /// |distort(xy) - pixel| <= kUndistortTolerancePx in both coordinates, |xy| below
  /// `radius_limit` (lens_radius_limit(), passed in by callers that invert many pixels) and a
  /// positive Jacobian determinant there. Damped Newton from the distorted point. False, xy
  /// untouched, when no such xy is found (the pixel has no ray on the unfolded branch).
  bool try_undistort(const glm::dvec2& pixel, glm::dvec2& xy, double radius_limit) const;
  /// try_undistort with lens_radius_limit(); throws Error naming the camera and the pixel
  /// ("impossible camera") when it fails.
  glm::dvec2 undistort(const glm::dvec2& pixel) const;
  /// Why the lens model is not one-to-one over this camera's image, or "" when it is: the
  /// radial function folds (or passes kMaxLensRadius) before it reaches the distorted radius
  /// of the image's farthest corner (pixel edges, -0.5 .. width - 0.5), or a pixel on the
  /// image's border or on a grid inside it (every 16th pixel) does not invert (try_undistort).
  /// World::render also inverts every pixel it draws and refuses one that does not.
  std::string lens_problem() const;
  /// Throws Error "camera '<id>': impossible camera: <lens_problem()>" when it is not "".
  void check_lens() const;
  /// Clip coordinates of a world point (see synmov/scene/camera.h), in double.
  glm::dvec4 to_clip(const glm::dvec3& world) const;
  /// The 4x4 clip-from-world matrix (column-major, glm convention), in double.
  glm::dmat4 clip_from_world() const;
};

/// Camera::look_at refuses a target closer than this to the eye, metres.
inline constexpr double kLookAtMinDistance = 1e-6;
/// ... and a view direction whose angle to +z has a sine below this, 1.
inline constexpr double kLookAtMinSine = 1e-6;

/// True when all `n` world points lie outside one plane of the view frustum of
/// `clip_from_world` (x >= -w, x <= w, y >= -w, y <= w, z >= 0; the far plane is at infinity):
/// then nothing they bound can be seen. A conservative test: points that pass may still be
/// invisible.
bool points_outside_frustum(const glm::dmat4& clip_from_world, const glm::dvec3* points, int n);

}  // namespace synmov
