// synmov base layer: what every other layer builds on and nothing in it knows of scenes or
// rendering: errors and named invariants, CPU-independent maths, random streams, images,
// hashes and the one parallel-for.
#pragma once

#include "synmov/base/binary_io.h"
#include "synmov/base/detmath.h"
#include "synmov/base/error.h"
#include "synmov/base/geometry2d.h"
#include "synmov/base/image.h"
#include "synmov/base/parallel.h"
#include "synmov/base/random.h"
