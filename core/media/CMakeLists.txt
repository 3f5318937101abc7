# Video files through FFmpeg's libraries (libavformat/libavcodec/libswscale). Private to swan_core:
# nothing FFmpeg appears in core/media's headers.
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswscale)
target_sources(swan_core PRIVATE
  video_reader.cc
  video_writer.cc)
target_link_libraries(swan_core PRIVATE PkgConfig::LIBAV)
