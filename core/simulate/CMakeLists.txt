target_sources(swan_core PRIVATE
  quadrotor.cc
  simulate.cc
  simulate_stage.cc
  # The FlightLog model type lives in core/model; it is listed here so that its owner (the
  # simulate stage) keeps its build entry next to its producer.
  ${PROJECT_SOURCE_DIR}/core/model/flight_log.cc)
