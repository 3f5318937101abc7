# The studio: scene descriptions, BVH motion capture, procedural subjects and sets (no GL).
target_sources(swan_core PRIVATE
  bird.cc
  bvh.cc
  studio_ground_truth.cc
  horse.cc
  humanoid.cc
  studio_geometry.cc
  studio_resources.cc
  studio_scene.cc
  studio_set.cc
  whale.cc)

# The model subject reads animated 3D model files with assimp (Debian's libassimp-dev).
find_package(assimp REQUIRED)
target_sources(swan_core PRIVATE model.cc studio_model.cc)
target_link_libraries(swan_core PRIVATE assimp::assimp)
