// synmov scene layer: the scene model, its loader and validator, the built-in museum, the
// camera, and the static geometry built from a scene.
#pragma once

#include "synmov/base.h"
#include "synmov/scene/camera.h"
#include "synmov/scene/cells.h"
#include "synmov/scene/loader.h"
#include "synmov/scene/model.h"
#include "synmov/scene/obstacle_map.h"
#include "synmov/scene/plan_layout.h"
#include "synmov/scene/plan_router.h"
#include "synmov/scene/static_geometry.h"
