target_sources(swan_core PRIVATE
  atomic_file.cc
  diagnostic.cc
  error.cc
  hash.cc
  log.cc
  npy.cc
  params.cc
  progress.cc
  rng.cc)
