target_sources(swan_core_tests PRIVATE
  bvh_test.cc
  studio_ground_truth_test.cc
  studio_scene_test.cc)
target_sources(swan_core_tests PRIVATE studio_model_test.cc)
