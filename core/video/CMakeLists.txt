target_sources(swan_core PRIVATE
  comfyui_client.cc
  comfyui_video.cc
  comfyui_workflow.cc
  studio_mapping.cc
  video_import.cc
  video_stage.cc)
