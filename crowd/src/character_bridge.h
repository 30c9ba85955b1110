// Private adapter between crowd/ and characters/: the animation class of each person (chosen
// by characters' velocity rules with hysteresis), the look-at joint rotations of people who
// stand and enjoy an exhibit, and the posed meshes for rendering. Only this adapter includes
// characters.h.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "synmov/lib.h"

namespace synmov::crowd {

struct VisitorDrive;  // synmov/crowd.h

class CharacterBridge {
 public:
  /// `animate`: keep a full animator (phase, joints) per person so posed meshes can be made;
  /// without it only the animation class is tracked (cheap).
  CharacterBridge(std::uint64_t seed, bool animate);
  ~CharacterBridge();

  /// A new person (ids dense from 1 in spawn order).
  void add(std::uint32_t id, glm::dvec2 position, glm::dvec2 velocity, double heading);
  /// Advances person `id` by dt seconds; `look` is a world point to look at, if any.
  /// `client`, when it has joints, sets the joint targets instead (a visitor a character client
  /// holds, issue 17).
  void update(std::uint32_t id, glm::dvec2 position, glm::dvec2 velocity, double heading,
              const std::optional<glm::dvec3>& look, double dt,
              const VisitorDrive* client = nullptr);
  /// Person `id` has left: frees its model and animator (about 0.9 MB each; a day of visitors
  /// kept them all). Its class stays readable; it must not be updated or posed again.
  void remove(std::uint32_t id);
  int anim_class(std::uint32_t id) const;
  std::string anim_name(std::uint32_t id) const;
  /// Appends the posed meshes of `ids` (needs animate). Throws Error otherwise.
  void pose(const std::vector<std::uint32_t>& ids, std::vector<Mesh>& dynamic,
            std::vector<Material>& materials) const;
  /// People added so far (the largest id).
  std::size_t size() const;
  /// Whether person `id` can be posed (added, not removed, and animated).
  bool posable(std::uint32_t id) const;
  /// Checkpoints: per person the class and, while animated, the animator state.
  void save_state(BinaryWriter& out) const;
  /// Rebuilds the saved people's models from the seed (draw_person_params) and gives their
  /// animators the saved state. Throws Error (BinaryReader's message) when the bytes do not fit
  /// or hold another number of people than `people` (checked before any model is built).
  void load_state(BinaryReader& in, std::size_t people);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace synmov::crowd
