// synmov core, the umbrella header: every public header of the three layers of lib/.
//   base/   errors, named invariants, random streams, images        (synmov/base.h)
//   scene/  scene model, loader, built-in museum, camera, geometry  (synmov/scene.h)
//   render/ draw list, renderer interface, shadows, oracle, i/o     (synmov/render.h)
// Frames and units: synmov/scene/camera.h and docs/frames.md. Code that needs one layer only
// includes that layer's header; existing code and the README example include this one.
#pragma once

#include "synmov/base.h"
#include "synmov/render.h"
#include "synmov/scene.h"
