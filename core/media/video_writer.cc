#include "core/media/video_writer.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/opt.h>
#include <libavutil/rational.h>
#include <libswscale/swscale.h>
}

#include <unistd.h>

#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <random>
#include <system_error>
#include <utility>

namespace swan::media {
namespace fs = std::filesystem;
namespace {

constexpr int kMaxSidePx = 16384;
constexpr double kMaxFps = 1000.0;
constexpr int kMaxCrf = 51;
constexpr std::array<std::string_view, 9> kX264Presets = {
    "ultrafast", "superfast", "veryfast", "faster", "fast", "medium", "slow", "slower", "veryslow"};
// MPEG-4 Part 2 quantiser range; CRF 0..51 maps linearly onto it (2 is near-transparent).
constexpr int kMpeg4MinQuantiser = 1;
constexpr int kMpeg4MaxQuantiser = 31;
// A keyframe at least every this many seconds, so players can seek.
constexpr double kKeyframeIntervalS = 2.0;

std::string AvErrorText(int code) {
  std::array<char, AV_ERROR_MAX_STRING_SIZE> text{};
  av_strerror(code, text.data(), text.size());
  return text.data();
}

Error IoError(const fs::path& path, const std::string& what, int code) {
  return Error{ErrorCode::kIo, "writing video '" + path.string() + "': " + what + " failed (" +
                                   AvErrorText(code) + ")"};
}

fs::path TemporaryPath(const fs::path& destination) {
  std::random_device device;
  return destination.parent_path() / ("." + destination.filename().string() + ".tmp-" +
                                      std::to_string(::getpid()) + "-" + std::to_string(device()));
}

int RoundUpToEven(int value) { return value + (value & 1); }

}  // namespace

Expected<void> VideoWriterOptions::Validate() const {
  if (crf < 0 || crf > kMaxCrf) {
    return MakeError(ErrorCode::kInvalidParams,
                     "video crf " + std::to_string(crf) + " is outside [0, 51]");
  }
  for (std::string_view name : kX264Presets) {
    if (name == preset) return {};
  }
  return MakeError(ErrorCode::kInvalidParams,
                   "unknown video preset \"" + preset +
                       "\"; valid presets are: ultrafast, superfast, veryfast, faster, fast, "
                       "medium, slow, slower, veryslow");
}

struct VideoWriter::State {
  fs::path destination;
  fs::path temporary;
  int width = 0;
  int height = 0;
  int frames = 0;
  std::string encoder;
  std::string note;
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  SwsContext* scaler = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  bool file_open = false;

  ~State() { Release(true); }

  // Frees FFmpeg's objects; with `remove_file` also deletes the temporary file.
  void Release(bool remove_file) {
    if (format != nullptr && file_open) avio_closep(&format->pb);
    file_open = false;
    avformat_free_context(format);
    format = nullptr;
    avcodec_free_context(&codec);
    sws_freeContext(scaler);
    scaler = nullptr;
    av_frame_free(&frame);
    av_packet_free(&packet);
    if (remove_file && !temporary.empty()) {
      std::error_code ec;
      fs::remove(temporary, ec);
    }
  }

  // Moves every packet the encoder has ready into the file.
  Expected<void> Drain() {
    while (true) {
      const int received = avcodec_receive_packet(codec, packet);
      if (received == AVERROR(EAGAIN) || received == AVERROR_EOF) return {};
      if (received < 0) return tl::unexpected(IoError(destination, "encoding", received));
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      const int written = av_interleaved_write_frame(format, packet);
      av_packet_unref(packet);
      if (written < 0) return tl::unexpected(IoError(destination, "writing a packet", written));
    }
  }
};

VideoWriter::VideoWriter() = default;
VideoWriter::~VideoWriter() = default;
VideoWriter::VideoWriter(VideoWriter&& other) noexcept = default;
VideoWriter& VideoWriter::operator=(VideoWriter&& other) noexcept = default;

bool VideoWriter::IsOpen() const { return state_ != nullptr; }
int VideoWriter::FramesWritten() const { return state_ ? state_->frames : 0; }
std::string_view VideoWriter::EncoderName() const {
  return state_ ? std::string_view(state_->encoder) : std::string_view();
}
std::string VideoWriter::Note() const { return state_ ? state_->note : std::string(); }

void VideoWriter::Abandon() { state_.reset(); }

Expected<void> VideoWriter::Open(const fs::path& path, int width, int height, double fps,
                                 const VideoWriterOptions& options) {
  Abandon();
  av_log_set_level(AV_LOG_QUIET);
  if (width < 1 || height < 1 || width > kMaxSidePx || height > kMaxSidePx) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "video size " + std::to_string(width) + "x" + std::to_string(height) +
                         " for '" + path.string() + "' is invalid; each side must be in [1, " +
                         std::to_string(kMaxSidePx) + "]");
  }
  if (!std::isfinite(fps) || fps <= 0.0 || fps > kMaxFps) {
    return MakeError(ErrorCode::kInvalidArgument, "video frame rate " + std::to_string(fps) +
                                                      " for '" + path.string() +
                                                      "' must be in (0, 1000] frames per second");
  }
  if (auto ok = options.Validate(); !ok) return ok;
  const std::string name = path.string();
  const AVOutputFormat* container = av_guess_format(nullptr, name.c_str(), nullptr);
  if (container == nullptr) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "cannot tell the video container from the name '" + name +
                         "'; use an extension such as .mp4, .mov or .mkv");
  }

  auto state = std::make_unique<State>();
  state->destination = path;
  state->width = width;
  state->height = height;
  if (!path.parent_path().empty()) {
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
    if (ec) {
      return MakeError(ErrorCode::kIo, "cannot create the folder '" + path.parent_path().string() +
                                           "': " + ec.message());
    }
  }
  state->temporary = TemporaryPath(path);

  const AVCodec* encoder = avcodec_find_encoder_by_name("libx264");
  if (encoder == nullptr) {
    encoder = avcodec_find_encoder(AV_CODEC_ID_MPEG4);
    state->note =
        "libx264 is not available in this FFmpeg build; the video is MPEG-4 Part 2 "
        "instead";
  }
  if (encoder == nullptr) {
    return MakeError(ErrorCode::kUnavailable,
                     "this FFmpeg build has neither the libx264 nor the mpeg4 encoder");
  }
  state->encoder = encoder->name;

  const std::string temporary = state->temporary.string();
  int code = avformat_alloc_output_context2(&state->format, container, nullptr, temporary.c_str());
  if (code < 0 || state->format == nullptr) {
    return tl::unexpected(IoError(path, "setting up the container", code));
  }
  state->codec = avcodec_alloc_context3(encoder);
  state->frame = av_frame_alloc();
  state->packet = av_packet_alloc();
  if (state->codec == nullptr || state->frame == nullptr || state->packet == nullptr) {
    return tl::unexpected(IoError(path, "allocating the encoder", AVERROR(ENOMEM)));
  }
  const AVRational rate = av_d2q(fps, 1 << 20);
  AVCodecContext* codec = state->codec;
  codec->width = RoundUpToEven(width);
  codec->height = RoundUpToEven(height);
  codec->pix_fmt = AV_PIX_FMT_YUV420P;
  codec->time_base = av_inv_q(rate);
  codec->framerate = rate;
  codec->gop_size = std::max(1, static_cast<int>(std::lround(fps * kKeyframeIntervalS)));
  codec->colorspace = AVCOL_SPC_SMPTE170M;
  codec->color_primaries = AVCOL_PRI_SMPTE170M;
  codec->color_trc = AVCOL_TRC_SMPTE170M;
  codec->color_range = AVCOL_RANGE_MPEG;
  if ((state->format->oformat->flags & AVFMT_GLOBALHEADER) != 0) {
    codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  }
  AVDictionary* codec_options = nullptr;
  if (state->encoder == "libx264") {
    av_dict_set(&codec_options, "preset", options.preset.c_str(), 0);
    av_dict_set(&codec_options, "crf", std::to_string(options.crf).c_str(), 0);
  } else {
    const int quantiser =
        kMpeg4MinQuantiser + options.crf * (kMpeg4MaxQuantiser - kMpeg4MinQuantiser) / kMaxCrf;
    codec->flags |= AV_CODEC_FLAG_QSCALE;
    codec->global_quality = FF_QP2LAMBDA * quantiser;
  }
  code = avcodec_open2(codec, encoder, &codec_options);
  av_dict_free(&codec_options);
  if (code < 0)
    return tl::unexpected(IoError(path, "opening the " + state->encoder + " encoder", code));

  state->stream = avformat_new_stream(state->format, nullptr);
  if (state->stream == nullptr) {
    return tl::unexpected(IoError(path, "adding the video stream", AVERROR(ENOMEM)));
  }
  state->stream->time_base = codec->time_base;
  state->stream->avg_frame_rate = rate;
  code = avcodec_parameters_from_context(state->stream->codecpar, codec);
  if (code < 0) return tl::unexpected(IoError(path, "describing the stream", code));

  code = avio_open(&state->format->pb, temporary.c_str(), AVIO_FLAG_WRITE);
  if (code < 0) return tl::unexpected(IoError(path, "creating '" + temporary + "'", code));
  state->file_open = true;
  AVDictionary* muxer_options = nullptr;
  av_dict_set(&muxer_options, "movflags", "+faststart", 0);
  code = avformat_write_header(state->format, &muxer_options);
  av_dict_free(&muxer_options);
  if (code < 0) return tl::unexpected(IoError(path, "writing the header", code));

  state->frame->format = codec->pix_fmt;
  state->frame->width = codec->width;
  state->frame->height = codec->height;
  code = av_frame_get_buffer(state->frame, 0);
  if (code < 0) return tl::unexpected(IoError(path, "allocating a frame", code));
  state->scaler =
      sws_getContext(codec->width, codec->height, AV_PIX_FMT_BGR24, codec->width, codec->height,
                     AV_PIX_FMT_YUV420P, SWS_BICUBIC, nullptr, nullptr, nullptr);
  if (state->scaler == nullptr) {
    return tl::unexpected(IoError(path, "setting up colour conversion", AVERROR(EINVAL)));
  }
  state_ = std::move(state);
  return {};
}

Expected<void> VideoWriter::Write(const cv::Mat& bgr) {
  if (!state_) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "VideoWriter::Write on a writer that is not open");
  }
  State& s = *state_;
  if (bgr.type() != CV_8UC3 || bgr.cols != s.width || bgr.rows != s.height) {
    return MakeError(
        ErrorCode::kInvalidArgument,
        "video frame for '" + s.destination.string() + "' must be " + std::to_string(s.width) +
            "x" + std::to_string(s.height) + " 8-bit BGR; got " + std::to_string(bgr.cols) + "x" +
            std::to_string(bgr.rows) + " of OpenCV type " + std::to_string(bgr.type()));
  }
  cv::Mat padded = bgr;
  if (s.codec->width != s.width || s.codec->height != s.height) {
    cv::copyMakeBorder(bgr, padded, 0, s.codec->height - s.height, 0, s.codec->width - s.width,
                       cv::BORDER_REPLICATE);
  }
  int code = av_frame_make_writable(s.frame);
  if (code < 0) {
    Error error = IoError(s.destination, "preparing a frame", code);
    Abandon();
    return tl::unexpected(error);
  }
  const std::uint8_t* source_planes[1] = {padded.data};
  const int source_strides[1] = {static_cast<int>(padded.step[0])};
  sws_scale(s.scaler, source_planes, source_strides, 0, padded.rows, s.frame->data,
            s.frame->linesize);
  s.frame->pts = s.frames;
  code = avcodec_send_frame(s.codec, s.frame);
  if (code < 0) {
    Error error = IoError(s.destination, "encoding frame " + std::to_string(s.frames), code);
    Abandon();
    return tl::unexpected(error);
  }
  if (auto drained = s.Drain(); !drained) {
    Abandon();
    return drained;
  }
  ++s.frames;
  return {};
}

Expected<void> VideoWriter::Close() {
  if (!state_) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "VideoWriter::Close on a writer that is not open");
  }
  State& s = *state_;
  if (s.frames == 0) {
    Error error{ErrorCode::kInvalidArgument,
                "no frames were written to '" + s.destination.string() + "'; nothing was saved"};
    Abandon();
    return tl::unexpected(error);
  }
  int code = avcodec_send_frame(s.codec, nullptr);
  Expected<void> result;
  if (code < 0) {
    result = tl::unexpected(IoError(s.destination, "flushing the encoder", code));
  } else {
    result = s.Drain();
  }
  if (result) {
    code = av_write_trailer(s.format);
    if (code < 0) result = tl::unexpected(IoError(s.destination, "finishing the file", code));
  }
  if (result) {
    code = avio_closep(&s.format->pb);
    s.file_open = false;
    if (code < 0) result = tl::unexpected(IoError(s.destination, "closing the file", code));
  }
  if (result) {
    std::error_code ec;
    fs::rename(s.temporary, s.destination, ec);
    if (ec) {
      result = MakeError(ErrorCode::kIo, "cannot move the finished video to '" +
                                             s.destination.string() + "': " + ec.message());
    } else {
      s.temporary.clear();
    }
  }
  state_.reset();
  return result;
}

}  // namespace swan::media
