# swan_ui: Qt 6 Widgets views, panels and view-models over swan_core; adapters between Qt and
# core types live in qt_adapter.{h,cc}. Never included by core/ or render/.
set(CMAKE_AUTOMOC ON)

add_library(swan_ui STATIC
  int64_spin_box.cc
  int64_spin_box.h
  main_window.cc
  main_window.h
  param_form.cc
  param_form.h
  pipeline_runner.cc
  pipeline_runner.h
  project_artifacts.cc
  project_artifacts.h
  project_session.cc
  project_session.h
  prompt_panel.cc
  prompt_panel.h
  qt_adapter.cc
  qt_adapter.h
  show_timeline.cc
  show_timeline.h
  show_view.cc
  show_view.h
  source_video_view.cc
  source_video_view.h
  stage_item_delegate.cc
  stage_item_delegate.h
  stage_list_model.cc
  stage_list_model.h
  stage_page.cc
  stage_page.h
  startup.cc
  startup.h
  timeline_widget.cc
  timeline_widget.h)
target_link_libraries(swan_ui PUBLIC swan_core swan_render Qt6::Widgets Qt6::OpenGLWidgets)
# Qt's signals/slots/emit keywords clash with other libraries' identifiers (oneTBB); SWAN's Qt
# code spells them Q_SIGNALS / Q_SLOTS / Q_EMIT.
target_compile_definitions(swan_ui PUBLIC QT_NO_KEYWORDS)
swan_target_defaults(swan_ui)
