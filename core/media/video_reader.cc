#include "core/media/video_reader.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/imgutils.h>
#include <libswscale/swscale.h>
}

#include <array>
#include <cmath>
#include <memory>
#include <system_error>

namespace swan::media {
namespace fs = std::filesystem;
namespace {

std::string AvErrorText(int code) {
  std::array<char, AV_ERROR_MAX_STRING_SIZE> text{};
  av_strerror(code, text.data(), text.size());
  return text.data();
}

// Everything FFmpeg allocates for one read, freed in reverse order.
struct Decoder {
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVPacket* packet = nullptr;
  AVFrame* frame = nullptr;
  SwsContext* scaler = nullptr;

  Decoder() = default;
  Decoder(const Decoder&) = delete;
  Decoder& operator=(const Decoder&) = delete;
  ~Decoder() {
    sws_freeContext(scaler);
    av_frame_free(&frame);
    av_packet_free(&packet);
    avcodec_free_context(&codec);
    avformat_close_input(&format);
  }
};

class Reader {
 public:
  Reader(const fs::path& path, const VideoReadLimits& limits, const Progress& progress)
      : path_(path), limits_(limits), progress_(progress) {}

  Expected<Video> Read() {
    std::error_code ec;
    if (!fs::is_regular_file(path_, ec)) {
      return MakeError(ErrorCode::kNotFound, "video file '" + path_.string() + "' does not exist");
    }
    if (limits_.max_frames < 1) {
      return MakeError(ErrorCode::kInvalidArgument, "max_frames must be at least 1");
    }
    av_log_set_level(AV_LOG_QUIET);
    const std::string name = path_.string();
    int code = avformat_open_input(&d_.format, name.c_str(), nullptr, nullptr);
    if (code < 0)
      return Corrupt("it is not a video file FFmpeg can open (" + AvErrorText(code) + ")");
    code = avformat_find_stream_info(d_.format, nullptr);
    if (code < 0) return Corrupt("its streams cannot be read (" + AvErrorText(code) + ")");
    const AVCodec* decoder = nullptr;
    stream_index_ = av_find_best_stream(d_.format, AVMEDIA_TYPE_VIDEO, -1, -1, &decoder, 0);
    if (stream_index_ < 0) return Corrupt("it has no video stream");
    if (decoder == nullptr) {
      return MakeError(ErrorCode::kUnavailable,
                       "video file '" + name + "' uses a codec this FFmpeg build cannot decode");
    }
    AVStream* stream = d_.format->streams[stream_index_];
    d_.codec = avcodec_alloc_context3(decoder);
    d_.packet = av_packet_alloc();
    d_.frame = av_frame_alloc();
    if (d_.codec == nullptr || d_.packet == nullptr || d_.frame == nullptr) {
      return MakeError(ErrorCode::kIo, "out of memory reading '" + name + "'");
    }
    code = avcodec_parameters_to_context(d_.codec, stream->codecpar);
    if (code >= 0) code = avcodec_open2(d_.codec, decoder, nullptr);
    if (code < 0) return Corrupt("its decoder does not start (" + AvErrorText(code) + ")");

    const int width = d_.codec->width;
    const int height = d_.codec->height;
    if (width < 1 || height < 1) return Corrupt("its video stream has no frame size");
    if (width > limits_.max_side_px || height > limits_.max_side_px) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "video file '" + name + "' is " + std::to_string(width) + "x" +
                           std::to_string(height) + ", larger than the limit of " +
                           std::to_string(limits_.max_side_px) + " pixels per side");
    }
    const AVRational rate = av_guess_frame_rate(d_.format, stream, nullptr);
    const double fps = rate.den > 0 ? av_q2d(rate) : 0.0;
    if (!std::isfinite(fps) || fps <= 0.0) return Corrupt("its video stream has no frame rate");
    expected_frames_ = stream->nb_frames;
    video_ = Video(width, height, fps);
    if (expected_frames_ > 0) {
      video_.Reserve(
          static_cast<int>(std::min<std::int64_t>(expected_frames_, limits_.max_frames)));
    }

    bool flushed = false;
    while (video_.FrameCount() < limits_.max_frames && !flushed) {
      if (progress_.IsCancelled()) {
        return MakeError(ErrorCode::kCancelled, "reading '" + name + "' was cancelled");
      }
      code = av_read_frame(d_.format, d_.packet);
      if (code == AVERROR_EOF) {
        code = avcodec_send_packet(d_.codec, nullptr);
        flushed = true;
      } else if (code < 0) {
        return Corrupt("reading a packet failed (" + AvErrorText(code) + ")");
      } else if (d_.packet->stream_index != stream_index_) {
        av_packet_unref(d_.packet);
        continue;
      } else {
        if ((d_.packet->flags & AV_PKT_FLAG_CORRUPT) != 0) {
          return Corrupt("it is truncated or damaged (a packet is cut short)");
        }
        code = avcodec_send_packet(d_.codec, d_.packet);
        av_packet_unref(d_.packet);
      }
      if (code < 0 && code != AVERROR_EOF) {
        return Corrupt("frame " + std::to_string(video_.FrameCount()) + " does not decode (" +
                       AvErrorText(code) + ")");
      }
      if (auto received = ReceiveFrames(); !received) return tl::unexpected(received.error());
    }

    if (video_.FrameCount() == 0) return Corrupt("no frame decodes");
    const std::int64_t wanted = std::min<std::int64_t>(expected_frames_, limits_.max_frames);
    if (expected_frames_ > 0 && video_.FrameCount() < wanted) {
      return Corrupt("it is truncated: only " + std::to_string(video_.FrameCount()) + " of " +
                     std::to_string(expected_frames_) + " frames decode");
    }
    return std::move(video_);
  }

 private:
  tl::unexpected<Error> Corrupt(const std::string& problem) const {
    return MakeError(ErrorCode::kCorruptData,
                     "video file '" + path_.string() + "' cannot be read: " + problem);
  }

  // Converts every frame the decoder has ready and appends it.
  Expected<void> ReceiveFrames() {
    while (video_.FrameCount() < limits_.max_frames) {
      const int code = avcodec_receive_frame(d_.codec, d_.frame);
      if (code == AVERROR(EAGAIN) || code == AVERROR_EOF) return {};
      if (code < 0) {
        return Corrupt("frame " + std::to_string(video_.FrameCount()) + " does not decode (" +
                       AvErrorText(code) + ")");
      }
      if (d_.frame->width != video_.Width() || d_.frame->height != video_.Height()) {
        av_frame_unref(d_.frame);
        return Corrupt("its frame size changes mid-stream");
      }
      const std::size_t frame_bytes =
          static_cast<std::size_t>(video_.Width()) * static_cast<std::size_t>(video_.Height()) * 3;
      if (video_.MemoryBytes() + frame_bytes > limits_.max_bytes) {
        av_frame_unref(d_.frame);
        return MakeError(ErrorCode::kInvalidArgument,
                         "video file '" + path_.string() + "' needs more than " +
                             std::to_string(limits_.max_bytes >> 20) +
                             " MiB of decoded frames; read fewer frames or a smaller video");
      }
      d_.scaler = sws_getCachedContext(d_.scaler, d_.frame->width, d_.frame->height,
                                       static_cast<AVPixelFormat>(d_.frame->format), video_.Width(),
                                       video_.Height(), AV_PIX_FMT_BGR24, SWS_BICUBIC, nullptr,
                                       nullptr, nullptr);
      if (d_.scaler == nullptr) {
        av_frame_unref(d_.frame);
        return Corrupt("its pixel format cannot be converted to BGR");
      }
      cv::Mat bgr(video_.Height(), video_.Width(), CV_8UC3);
      std::uint8_t* target_planes[1] = {bgr.data};
      const int target_strides[1] = {static_cast<int>(bgr.step[0])};
      sws_scale(d_.scaler, d_.frame->data, d_.frame->linesize, 0, d_.frame->height, target_planes,
                target_strides);
      av_frame_unref(d_.frame);
      if (auto appended = video_.AppendFrame(std::move(bgr)); !appended) return appended;
      if (expected_frames_ > 0) {
        const double total =
            static_cast<double>(std::min<std::int64_t>(expected_frames_, limits_.max_frames));
        progress_.Report(video_.FrameCount() / total, "decoding frames");
      }
    }
    return {};
  }

  fs::path path_;
  VideoReadLimits limits_;
  const Progress& progress_;
  Decoder d_;
  int stream_index_ = -1;
  std::int64_t expected_frames_ = 0;
  Video video_;
};

}  // namespace

Expected<Video> ReadVideoFile(const fs::path& path, const VideoReadLimits& limits,
                              const Progress& progress) {
  Reader reader(path, limits, progress);
  return reader.Read();
}

}  // namespace swan::media
