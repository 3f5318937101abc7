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
