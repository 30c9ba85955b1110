# characters: three-part key-frame people, animation classes, transitions, joint control, MD3.
synmov_module(characters
  SOURCES
    src/animator.cpp
    src/md3.cpp
    src/pose.cpp
    src/procedural.cpp
    src/quat.cpp
  DEPS synmov::lib)
