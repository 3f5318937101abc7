target_sources(swan_core_tests PRIVATE
  atomic_file_test.cc
  hash_test.cc
  npy_test.cc
  params_test.cc
  progress_test.cc
  rng_test.cc)
