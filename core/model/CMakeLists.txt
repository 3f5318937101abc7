target_sources(swan_core PRIVATE
  any_show.cc
  artifact_io.cc
  drone_track.cc
  flight_phase.cc
  frame_store.cc
  led_track.cc
  mask_sequence.cc
  piecewise_polynomial.cc
  safe_show.cc
  safety_certificate.cc
  show.cc
  show_io.cc
  show_plan.cc
  track_set.cc
  vehicle_preset.cc
  video.cc)
