target_sources(swan_core PRIVATE
  background_plate.cc
  classical.cc
  color_model.cc
  isnet.cc
  mask_ops.cc
  metrics.cc
  segment_stage.cc
  set_motion.cc
  temporal.cc)
# DIS optical flow (temporal consistency) and the DNN module (the isnet backend).
target_link_libraries(swan_core PRIVATE opencv_video opencv_dnn)
