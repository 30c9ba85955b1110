// Private: the people state a World steps forward (world.cpp) and checkpoints (checkpoint.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "synmov/characters.h"
#include "synmov/world.h"
#ifdef SYNMOV_WORLD_HAVE_CROWD
#include "synmov/crowd.h"
#endif

namespace synmov {

// The simulation state of `frame`; rebuilt from frame 0 when an earlier frame is asked for.
struct World::People {
  int frame = -1;  ///< frame the state below describes; -1 = not started
#ifdef SYNMOV_WORLD_HAVE_CROWD
  std::unique_ptr<crowd::CrowdSimulation> crowd;
#endif
  std::vector<CharacterModel> models;  ///< one per placement (derived from the scene)
  std::vector<Animator> animators;     ///< one per placement (state)
  std::vector<std::uint16_t> ids;      ///< one per placement (derived from the scene)
};

}  // namespace synmov
