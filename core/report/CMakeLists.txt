target_sources(swan_core PRIVATE
  flight_metrics.cc
  report.cc
  report_stage.cc
  show_shape.cc
  svg_chart.cc)
