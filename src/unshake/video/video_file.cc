// Video files through FFmpeg's libraries (video_file.h). Every FFmpeg object lives in a
// unique_ptr with its own free function, so an exception anywhere (a corrupt packet, a full
// disk) frees the whole chain and the sink's temporary goes with it.
#include "unshake/video/video_file.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/opt.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <mutex>

#include "unshake/image/color.h"
#include "unshake/image/image_io.h"
#include "unshake/util/atomic_file.h"
#include "unshake/util/errors.h"
#include "unshake/util/memory_budget.h"

namespace unshake {

namespace {

constexpr int kMaxSide = 16384;
constexpr AVRational kNanoseconds = {1, 1'000'000'000};
// Chroma interpolated in full (not the fast nearest-neighbour path) and rounded accurately:
// the round trip decode → encode → decode must not drift by a grey level per pass.
constexpr int kSwsFlags = SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT | SWS_FULL_CHR_H_INP;
const char* const kPartial = ".unshake-partial";

// --- RAII for the FFmpeg objects -------------------------------------------------------------

struct InputCloser {
  void operator()(AVFormatContext* c) const { avformat_close_input(&c); }
};
struct OutputCloser {
  void operator()(AVFormatContext* c) const {
    if (c->pb && !(c->oformat->flags & AVFMT_NOFILE)) avio_closep(&c->pb);
    avformat_free_context(c);
  }
};
struct CodecFreer {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
struct FrameFreer {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
struct PacketFreer {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
struct SwsFreer {
  void operator()(SwsContext* c) const { sws_freeContext(c); }
};
using InputPtr = std::unique_ptr<AVFormatContext, InputCloser>;
using OutputPtr = std::unique_ptr<AVFormatContext, OutputCloser>;
using CodecPtr = std::unique_ptr<AVCodecContext, CodecFreer>;
using FramePtr = std::unique_ptr<AVFrame, FrameFreer>;
using PacketPtr = std::unique_ptr<AVPacket, PacketFreer>;
using SwsPtr = std::unique_ptr<SwsContext, SwsFreer>;

std::string AvError(int code) {
  std::array<char, AV_ERROR_MAX_STRING_SIZE> text{};
  av_strerror(code, text.data(), text.size());
  return text.data();
}

// Throws IoError(path, "<step>: <FFmpeg's reason>") for a negative FFmpeg return code.
int Check(int code, const std::filesystem::path& path, const std::string& step) {
  if (code < 0) throw IoError(path.string(), step + ": " + AvError(code));
  return code;
}

template <typename T>
T* CheckAlloc(T* object, const std::filesystem::path& path, const char* what) {
  if (!object) throw IoError(path.string(), std::string("out of memory for the ") + what);
  return object;
}

// FFmpeg logs to stderr at "info" by default (x264 prints its statistics on every close); our
// errors carry FFmpeg's reason already. An application that chose a level keeps it.
void QuietFfmpegLog() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (av_log_get_level() == AV_LOG_INFO) av_log_set_level(AV_LOG_ERROR);
  });
}

// --- Reading the container -------------------------------------------------------------------

InputPtr OpenInput(const std::filesystem::path& path) {
  QuietFfmpegLog();
  AVFormatContext* raw = nullptr;
  Check(avformat_open_input(&raw, path.c_str(), nullptr, nullptr), path, "cannot open as a video");
  InputPtr input(raw);
  Check(avformat_find_stream_info(input.get(), nullptr), path, "cannot read the stream layout");
  return input;
}

AVStream* VideoStream(AVFormatContext& input, const std::filesystem::path& path) {
  const int index = av_find_best_stream(&input, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (index < 0) throw IoError(path.string(), "no video stream");
  return input.streams[index];
}

void CheckFrameSize(int width, int height, const std::filesystem::path& path) {
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  if (width <= 0 || height <= 0) throw IoError(path.string(), "video of no size (" + size + ")");
  if (width > kMaxSide || height > kMaxSide ||
      static_cast<double>(width) * height > MaxImagePixels()) {
    throw IoError(path.string(), "video frames of " + size +
                                     " exceed the limit (16384 px a side, " +
                                     std::to_string(static_cast<int>(MaxImagePixels() / 1e6)) +
                                     " megapixels of the " + MemoryBudgetText() + ")");
  }
}

AVRational FrameRate(const AVStream& stream) {
  if (stream.avg_frame_rate.num > 0 && stream.avg_frame_rate.den > 0) return stream.avg_frame_rate;
  if (stream.r_frame_rate.num > 0 && stream.r_frame_rate.den > 0) return stream.r_frame_rate;
  return {0, 1};
}

int64_t StartTicks(const AVStream& stream) {
  return stream.start_time == AV_NOPTS_VALUE ? 0 : stream.start_time;
}

int64_t DurationNs(const AVFormatContext& input, const AVStream& stream) {
  if (stream.duration != AV_NOPTS_VALUE && stream.duration > 0) {
    return av_rescale_q(stream.duration, stream.time_base, kNanoseconds);
  }
  if (input.duration != AV_NOPTS_VALUE && input.duration > 0) {
    return av_rescale_q(input.duration, AV_TIME_BASE_Q, kNanoseconds);
  }
  return 0;
}

// The stored count where the container has one (MP4/MOV sample tables), else the duration at
// the average rate (MKV stores neither count nor per-stream duration reliably).
int FrameCount(const AVFormatContext& input, const AVStream& stream) {
  if (stream.nb_frames > 0) return static_cast<int>(stream.nb_frames);
  const double seconds = DurationNs(input, stream) * 1e-9;
  return static_cast<int>(std::lround(seconds * av_q2d(FrameRate(stream))));
}

// Container timestamp relative to the stream's start, in ns; -1 where there is none.
int64_t PtsNs(int64_t pts, const AVStream& stream) {
  if (pts == AV_NOPTS_VALUE) return -1;
  return av_rescale_q(pts - StartTicks(stream), stream.time_base, kNanoseconds);
}

// --- Pixel conversion ------------------------------------------------------------------------

// The yuvj* formats are yuv* at full range; swscale wants the range said separately.
AVPixelFormat WithoutJpegRange(AVPixelFormat format, bool& full_range) {
  switch (format) {
    case AV_PIX_FMT_YUVJ420P:
      full_range = true;
      return AV_PIX_FMT_YUV420P;
    case AV_PIX_FMT_YUVJ422P:
      full_range = true;
      return AV_PIX_FMT_YUV422P;
    case AV_PIX_FMT_YUVJ444P:
      full_range = true;
      return AV_PIX_FMT_YUV444P;
    case AV_PIX_FMT_YUVJ440P:
      full_range = true;
      return AV_PIX_FMT_YUV440P;
    case AV_PIX_FMT_YUVJ411P:
      full_range = true;
      return AV_PIX_FMT_YUV411P;
    default:
      return format;
  }
}

// A swscale context between one YUV layout and 8-bit BGR (or grey), with the stream's matrix
// (BT.601 where untagged, as FFmpeg's own tools assume) and range. Rebuilt only when the
// frames' format changes.
class Converter {
 public:
  // YUV (format, colour space, range) → BGR24.
  SwsContext* ToBgr(cv::Size size, AVPixelFormat format, AVColorSpace space, bool full_range) {
    const AVPixelFormat plain = WithoutJpegRange(format, full_range);
    return Get(size, plain, AV_PIX_FMT_BGR24, space, full_range);
  }
  // BGR24 or GRAY8 → YUV (format, colour space, range).
  SwsContext* FromBgr(cv::Size size, AVPixelFormat source, AVPixelFormat format, AVColorSpace space,
                      bool full_range) {
    return Get(size, source, format, space, full_range);
  }

 private:
  SwsContext* Get(cv::Size size, AVPixelFormat from, AVPixelFormat to, AVColorSpace space,
                  bool full_range) {
    const Key key{size.width, size.height, from, to, space, full_range};
    if (context_ && key == key_) return context_.get();
    context_.reset(sws_getContext(size.width, size.height, from, size.width, size.height, to,
                                  kSwsFlags, nullptr, nullptr, nullptr));
    if (!context_) return nullptr;
    const int* matrix = sws_getCoefficients(space);
    // The YUV side's range is the stream's; the BGR side is always full range.
    const bool yuv_source = to == AV_PIX_FMT_BGR24;
    sws_setColorspaceDetails(context_.get(), matrix, yuv_source ? full_range : 1, matrix,
                             yuv_source ? 1 : full_range, 0, 1 << 16, 1 << 16);
    key_ = key;
    return context_.get();
  }

  struct Key {
    int width = 0, height = 0;
    AVPixelFormat from = AV_PIX_FMT_NONE, to = AV_PIX_FMT_NONE;
    AVColorSpace space = AVCOL_SPC_UNSPECIFIED;
    bool full_range = false;
    bool operator==(const Key&) const = default;
  };
  SwsPtr context_;
  Key key_;
};

// A frame of FFmpeg's own allocation: rows aligned and padded, since swscale's SIMD reads up
// to 16 bytes past a row's end (valgrind catches it on an 854-pixel-wide cv::Mat).
FramePtr PaddedFrame(AVPixelFormat format, cv::Size size, const std::filesystem::path& path) {
  FramePtr frame(CheckAlloc(av_frame_alloc(), path, "frame"));
  frame->format = format;
  frame->width = size.width;
  frame->height = size.height;
  Check(av_frame_get_buffer(frame.get(), 0), path, "cannot allocate a frame");
  return frame;
}

// The first plane of a packed frame (BGR24, GRAY8) as a cv::Mat header, no copy.
cv::Mat PackedPlane(const AVFrame& frame, int type) {
  return cv::Mat(frame.height, frame.width, type, frame.data[0], frame.linesize[0]);
}

// --- The source ------------------------------------------------------------------------------

class VideoFileSource : public FrameSource {
 public:
  explicit VideoFileSource(const std::filesystem::path& path) : path_(path) {
    input_ = OpenInput(path);
    stream_ = VideoStream(*input_, path);
    CheckFrameSize(stream_->codecpar->width, stream_->codecpar->height, path);
    size_ = {stream_->codecpar->width, stream_->codecpar->height};
    count_ = FrameCount(*input_, *stream_);
    frame_rate_hz_ = av_q2d(FrameRate(*stream_));
    SkipOtherStreams();
    OpenDecoder();
    packet_.reset(CheckAlloc(av_packet_alloc(), path, "packet"));
    frame_.reset(CheckAlloc(av_frame_alloc(), path, "frame"));
  }

  int frame_count() const override { return count_; }
  cv::Size frame_size() const override { return size_; }
  double frame_rate_hz() const override { return frame_rate_hz_; }

  bool Read(VideoFrame& frame) override {
    if (!ReceiveFrame()) return false;
    frame.encoded = ToBgr(*frame_);
    frame.linear = EncodedToLinear(frame.encoded);
    frame.index = next_++;
    frame.pts_ns = PtsNs(frame_->best_effort_timestamp, *stream_);
    av_frame_unref(frame_.get());
    return true;
  }

 private:
  // The demuxer then skips the audio and data packets instead of handing them to us.
  void SkipOtherStreams() {
    for (unsigned i = 0; i < input_->nb_streams; ++i) {
      if (input_->streams[i] != stream_) input_->streams[i]->discard = AVDISCARD_ALL;
    }
  }

  void OpenDecoder() {
    const AVCodec* codec = avcodec_find_decoder(stream_->codecpar->codec_id);
    if (!codec) {
      throw IoError(path_.string(), std::string("no decoder for its video codec ") +
                                        avcodec_get_name(stream_->codecpar->codec_id));
    }
    decoder_.reset(CheckAlloc(avcodec_alloc_context3(codec), path_, "decoder"));
    Check(avcodec_parameters_to_context(decoder_.get(), stream_->codecpar), path_,
          "cannot set up the decoder");
    decoder_->pkt_timebase = stream_->time_base;
    decoder_->thread_count = 0;  // as many as there are cores
    Check(avcodec_open2(decoder_.get(), codec, nullptr), path_, "cannot open the decoder");
  }

  // The next decoded frame into frame_, feeding packets as the decoder asks; false at the end.
  bool ReceiveFrame() {
    while (true) {
      const int result = avcodec_receive_frame(decoder_.get(), frame_.get());
      if (result == 0) return true;
      if (result == AVERROR_EOF) return false;
      if (result != AVERROR(EAGAIN)) Check(result, path_, FrameLabel() + ": cannot decode");
      SendNextPacket();
    }
  }

  // One packet of the video stream to the decoder, or the end-of-stream flush.
  void SendNextPacket() {
    const int read = av_read_frame(input_.get(), packet_.get());
    if (read == AVERROR_EOF) {
      Check(avcodec_send_packet(decoder_.get(), nullptr), path_, "cannot finish decoding");
      return;
    }
    Check(read, path_, FrameLabel() + ": cannot read");
    const int sent = packet_->stream_index == stream_->index
                         ? avcodec_send_packet(decoder_.get(), packet_.get())
                         : 0;
    av_packet_unref(packet_.get());
    Check(sent, path_, FrameLabel() + ": cannot decode");
  }

  cv::Mat ToBgr(const AVFrame& decoded) {
    if (decoded.width != size_.width || decoded.height != size_.height) {
      throw IoError(path_.string(), FrameLabel() + " is " + std::to_string(decoded.width) + "x" +
                                        std::to_string(decoded.height) + ", the stream " +
                                        std::to_string(size_.width) + "x" +
                                        std::to_string(size_.height));
    }
    SwsContext* sws = converter_.ToBgr(size_, static_cast<AVPixelFormat>(decoded.format),
                                       decoded.colorspace, decoded.color_range == AVCOL_RANGE_JPEG);
    if (!sws) {
      throw IoError(path_.string(), std::string("no conversion to BGR from pixel format ") +
                                        av_get_pix_fmt_name(AVPixelFormat(decoded.format)));
    }
    if (!bgr_) bgr_ = PaddedFrame(AV_PIX_FMT_BGR24, size_, path_);
    sws_scale(sws, decoded.data, decoded.linesize, 0, size_.height, bgr_->data, bgr_->linesize);
    return PackedPlane(*bgr_, CV_8UC3).clone();  // continuous, and owned by the frame
  }

  std::string FrameLabel() const { return "frame " + std::to_string(next_); }

  std::filesystem::path path_;
  InputPtr input_;
  AVStream* stream_ = nullptr;
  CodecPtr decoder_;
  PacketPtr packet_;
  FramePtr frame_;
  FramePtr bgr_;  // swscale's output, copied into each frame's Mat
  Converter converter_;
  cv::Size size_;
  int count_ = 0;
  double frame_rate_hz_ = 0;
  int next_ = 0;
};

// --- The sink --------------------------------------------------------------------------------

std::filesystem::path PartialPath(const std::filesystem::path& output) {
  std::filesystem::path name = output.stem();
  name += kPartial;
  name += output.extension();
  return output.parent_path() / name;
}

std::string StreamLabel(const AVStream& stream) {
  std::array<char, AV_FOURCC_MAX_STRING_SIZE> tag{};
  av_fourcc_make_string(tag.data(), stream.codecpar->codec_tag);
  return "stream " + std::to_string(stream.index) + " (" +
         av_get_media_type_string(stream.codecpar->codec_type) + ", " +
         avcodec_get_name(stream.codecpar->codec_id) + ", " + tag.data() + ")";
}

bool FullRange(const AVStream& stream) {
  bool full = stream.codecpar->color_range == AVCOL_RANGE_JPEG;
  WithoutJpegRange(static_cast<AVPixelFormat>(stream.codecpar->format), full);
  return full;
}

// The display matrix (a phone held upright) goes along, or the output plays sideways.
void CopyRotation(const AVStream& from, AVStream& to) {
#if LIBAVCODEC_VERSION_INT >= AV_VERSION_INT(60, 31, 102)
  const AVPacketSideData* matrix = av_packet_side_data_get(
      from.codecpar->coded_side_data, from.codecpar->nb_coded_side_data, AV_PKT_DATA_DISPLAYMATRIX);
  if (!matrix) return;
  AVPacketSideData* copy =
      av_packet_side_data_new(&to.codecpar->coded_side_data, &to.codecpar->nb_coded_side_data,
                              AV_PKT_DATA_DISPLAYMATRIX, matrix->size, 0);
  if (copy) std::memcpy(copy->data, matrix->data, matrix->size);
#else
  size_t size = 0;
  const uint8_t* matrix = av_stream_get_side_data(&from, AV_PKT_DATA_DISPLAYMATRIX, &size);
  if (!matrix) return;
  uint8_t* copy = av_stream_new_side_data(&to, AV_PKT_DATA_DISPLAYMATRIX, size);
  if (copy) std::memcpy(copy, matrix, size);
#endif
}

// The file the sink writes until Commit: removed when dropped, so a sink that throws in its
// constructor (after the file exists) or is never committed leaves nothing behind.
class PartialFile {
 public:
  explicit PartialFile(std::filesystem::path path) : path_(std::move(path)) {}
  PartialFile(const PartialFile&) = delete;
  PartialFile& operator=(const PartialFile&) = delete;
  ~PartialFile() {
    std::error_code ignored;
    if (!kept_) std::filesystem::remove(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }
  const char* c_str() const { return path_.c_str(); }
  void MoveTo(const std::filesystem::path& target) {
    RequireReplaceableOutput(target);
    std::error_code error;
    std::filesystem::rename(path_, target, error);
    if (error) {
      throw IoError(target.string(), "cannot move the video into place: " + error.message());
    }
    kept_ = true;
  }

 private:
  std::filesystem::path path_;
  bool kept_ = false;
};

// The input's tag where the container has no other for the codec (as ffmpeg -c copy does):
// MOV then takes gpmd by its tag; otherwise 0, and the muxer picks its own.
uint32_t CopiedTag(const AVOutputFormat& format, const AVCodecParameters& codec) {
  unsigned int own_tag = 0;
  if (!format.codec_tag || av_codec_get_id(format.codec_tag, codec.codec_tag) == codec.codec_id ||
      !av_codec_get_tag2(format.codec_tag, codec.codec_id, &own_tag)) {
    return codec.codec_tag;
  }
  return 0;
}

class VideoFileSinkImpl : public VideoFileSink {
 public:
  VideoFileSinkImpl(const std::filesystem::path& output, const std::filesystem::path& input,
                    const VideoFileSinkOptions& options)
      : output_(output), partial_(PartialPath(output)) {
    OpenInputSide(input);
    if (!SetUpOutput(options, /*try_unlisted=*/true)) SetUpOutput(options, false);
    yuv_ = PaddedFrame(encoder_->pix_fmt, size_, output_);
    packet_.reset(CheckAlloc(av_packet_alloc(), output_, "packet"));
    pending_.reset(CheckAlloc(av_packet_alloc(), output_, "packet"));
  }

  const std::vector<std::string>& notes() const override { return notes_; }

  void Write(const VideoFrame& frame) override {
    Require(!committed_, output_.string() + ": frame written after Commit");
    const cv::Mat encoded =
        frame.linear.empty() ? frame.encoded : EncodeForWriting(frame.linear, {});
    Require(encoded.size() == size_ && encoded.depth() == CV_8U &&
                (encoded.channels() == 3 || encoded.channels() == 1),
            output_.string() + ": frame " + std::to_string(frame.index) +
                " is not an 8-bit BGR or grey image of the input's size");
    const int64_t pts_ns = frame.pts_ns >= 0 ? frame.pts_ns : IndexNs(frame.index);
    FillYuv(encoded, EncoderPts(pts_ns));
    Encode(yuv_.get());
    ++frames_;
    end_ns_ = pts_ns + IndexNs(1);
    CopyPacketsBefore(end_ns_, /*last=*/false);
  }

  void Commit() override {
    Require(!committed_, output_.string() + ": committed twice");
    Require(frames_ > 0, output_.string() + ": no frame was written");
    Encode(nullptr);
    CopyPacketsBefore(end_ns_, /*last=*/true);
    Check(av_write_trailer(output_context_.get()), output_, "cannot finish the file");
    Check(avio_closep(&output_context_->pb), output_, "cannot write the file");
    partial_.MoveTo(output_);
    committed_ = true;
  }

 private:
  // --- Set-up, in the order the constructor runs it ---

  void OpenInputSide(const std::filesystem::path& input) {
    input_ = OpenInput(input);
    input_video_ = VideoStream(*input_, input);
    CheckFrameSize(input_video_->codecpar->width, input_video_->codecpar->height, input);
    size_ = {input_video_->codecpar->width, input_video_->codecpar->height};
    frame_rate_ = FrameRate(*input_video_);
    if (frame_rate_.num <= 0) throw IoError(input.string(), "video without a frame rate");
    origin_ns_ = av_rescale_q(StartTicks(*input_video_), input_video_->time_base, kNanoseconds);
  }

  // The muxer, the encoder and the streams, up to the file's header (where muxers check the
  // streams: Matroska refuses data streams only there). With `try_unlisted`, streams whose
  // codec the container does not list are tried too (MOV takes gpmd by its tag, unlisted);
  // false if the muxer then refuses, and nothing else failed.
  bool SetUpOutput(const VideoFileSinkOptions& options, bool try_unlisted) {
    output_context_.reset();
    encoder_.reset();
    notes_.clear();
    CreateOutput();
    AddVideoStream(options);
    const bool tried_unlisted = AddCopiedStreams(try_unlisted);
    OpenOutputFile();
    const int result = WriteHeader(tried_unlisted);
    if (result >= 0) return true;
    if (!tried_unlisted) Check(result, output_, "cannot start the file");
    return false;
  }

  void CreateOutput() {
    // From the output's own name: FFmpeg's complaint would name the temporary.
    const AVOutputFormat* format = av_guess_format(nullptr, output_.c_str(), nullptr);
    if (!format) {
      throw IoError(output_.string(), "no container for the extension '" +
                                          output_.extension().string() +
                                          "' (use .mp4, .mov, .mkv)");
    }
    AVFormatContext* raw = nullptr;
    Check(avformat_alloc_output_context2(&raw, format, nullptr, partial_.c_str()), output_,
          "cannot set up the container");
    output_context_.reset(raw);
    av_dict_copy(&output_context_->metadata, input_->metadata, 0);
  }

  void AddVideoStream(const VideoFileSinkOptions& options) {
    if (size_.width % 2 || size_.height % 2) {
      throw IoError(output_.string(), "odd frame size " + std::to_string(size_.width) + "x" +
                                          std::to_string(size_.height) +
                                          ": 4:2:0 video needs even sides");
    }
    const AVCodec* codec = ChooseEncoder(options.encoder);
    encoder_.reset(CheckAlloc(avcodec_alloc_context3(codec), output_, "encoder"));
    SetEncoderParameters(*codec, options.crf);
    Check(avcodec_open2(encoder_.get(), codec, nullptr), output_,
          std::string("cannot open the ") + codec->name + " encoder");
    video_out_ = CheckAlloc(avformat_new_stream(output_context_.get(), nullptr), output_, "stream");
    Check(avcodec_parameters_from_context(video_out_->codecpar, encoder_.get()), output_,
          "cannot describe the video stream");
    video_out_->time_base = encoder_->time_base;
    video_out_->avg_frame_rate = frame_rate_;
    video_out_->disposition = input_video_->disposition;
    CopyVideoMetadata();
    CopyRotation(*input_video_, *video_out_);
  }

  const AVCodec* ChooseEncoder(const std::string& name) {
    if (name.empty() || name == "libx264") {
      if (const AVCodec* x264 = avcodec_find_encoder_by_name("libx264")) return x264;
      if (!name.empty()) throw IoError(output_.string(), "this FFmpeg has no libx264 encoder");
      notes_.push_back("video: this FFmpeg has no libx264; encoded with mpeg4 at qscale 2");
    } else if (name != "mpeg4") {
      throw IoError(output_.string(), "unknown encoder '" + name + "' (libx264 or mpeg4)");
    }
    const AVCodec* mpeg4 = avcodec_find_encoder(AV_CODEC_ID_MPEG4);
    if (!mpeg4) throw IoError(output_.string(), "this FFmpeg has no mpeg4 encoder");
    return mpeg4;
  }

  void SetEncoderParameters(const AVCodec& codec, int crf) {
    AVCodecContext& e = *encoder_;
    e.width = size_.width;
    e.height = size_.height;
    e.pix_fmt = AV_PIX_FMT_YUV420P;
    e.framerate = frame_rate_;
    e.time_base = input_video_->time_base;
    e.sample_aspect_ratio = input_video_->codecpar->sample_aspect_ratio;
    // H.264 says its range in the stream; MPEG-4 part 2 as FFmpeg writes it does not, and MOV's
    // colour box has no range flag, so full range would play back as limited there.
    const bool x264 = std::strcmp(codec.name, "libx264") == 0;
    e.color_range = x264 && FullRange(*input_video_) ? AVCOL_RANGE_JPEG : AVCOL_RANGE_MPEG;
    e.colorspace = input_video_->codecpar->color_space;
    e.color_primaries = input_video_->codecpar->color_primaries;
    e.color_trc = input_video_->codecpar->color_trc;
    e.thread_count = 0;
    if (output_context_->oformat->flags & AVFMT_GLOBALHEADER) {
      e.flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    }
    if (x264) {
      av_opt_set(e.priv_data, "preset", "veryfast", 0);
      av_opt_set_double(e.priv_data, "crf", crf, 0);
    } else {
      // MPEG-4 part 2 caps the time base's denominator at 65535 (GoPro's 1/90000 is over);
      // frame ticks then round timestamps to whole frames, which a constant rate keeps.
      if (e.time_base.den > 65535) e.time_base = av_inv_q(frame_rate_);
      e.flags |= AV_CODEC_FLAG_QSCALE;
      e.global_quality = 2 * FF_QP2LAMBDA;
    }
  }

  // The timecode goes along (the MP4/MOV muxer writes a tmcd track from it); "encoder"
  // named the camera's encoder, no longer true.
  void CopyVideoMetadata() {
    av_dict_copy(&video_out_->metadata, input_video_->metadata, 0);
    av_dict_set(&video_out_->metadata, "encoder", nullptr, 0);
  }

  // Audio and data streams, packet by packet, where the container can hold their codec: those
  // it lists, and with `try_unlisted` those it may take by their tag. Whether it tried one.
  bool AddCopiedStreams(bool try_unlisted) {
    copied_.assign(input_->nb_streams, nullptr);
    passed_end_.assign(input_->nb_streams, false);
    bool tried_unlisted = false;
    for (unsigned i = 0; i < input_->nb_streams; ++i) {
      AVStream& in = *input_->streams[i];
      if (&in == input_video_) continue;
      const AVMediaType type = in.codecpar->codec_type;
      const Fit fit = MuxerFit(*in.codecpar);
      if (type != AVMEDIA_TYPE_AUDIO && type != AVMEDIA_TYPE_DATA) {
        notes_.push_back(StreamLabel(in) + ": not copied (only audio and data streams are)");
      } else if (fit == Fit::kListed || (fit == Fit::kUnlisted && try_unlisted)) {
        copied_[i] = AddCopy(in);
        tried_unlisted |= fit == Fit::kUnlisted;
      } else {
        notes_.push_back(StreamLabel(in) + NotCopiedReason(in));
      }
    }
    for (unsigned i = 0; i < input_->nb_streams; ++i) {
      input_->streams[i]->discard = copied_[i] ? AVDISCARD_DEFAULT : AVDISCARD_ALL;
    }
    return tried_unlisted;
  }

  enum class Fit { kListed, kUnlisted, kNever };
  // A codec the muxer lists; one it does not (it may still take it by its tag); no codec at
  // all (tmcd, GoPro's fdsc: FFmpeg knows no codec for them, no muxer copies them).
  Fit MuxerFit(const AVCodecParameters& codec) const {
    if (codec.codec_id == AV_CODEC_ID_NONE) return Fit::kNever;
    const int listed =
        avformat_query_codec(output_context_->oformat, codec.codec_id, FF_COMPLIANCE_NORMAL);
    return listed == 1 ? Fit::kListed : Fit::kUnlisted;
  }

  // Trying an unlisted stream, a refusal is expected, and FFmpeg's complaint about it is
  // silenced where the level is ours (QuietFfmpegLog).
  int WriteHeader(bool expect_refusal) {
    const int level = av_log_get_level();
    const bool silence = expect_refusal && level == AV_LOG_ERROR;
    if (silence) av_log_set_level(AV_LOG_FATAL);
    const int result = avformat_write_header(output_context_.get(), nullptr);
    if (silence) av_log_set_level(level);
    return result;
  }

  // A timecode track has no codec FFmpeg copies, but the MP4/MOV muxer writes a new one from
  // the video's timecode tag, which CopyVideoMetadata keeps.
  std::string NotCopiedReason(const AVStream& stream) const {
    const std::string muxer = output_context_->oformat->name;
    const AVDictionaryEntry* timecode = av_dict_get(video_out_->metadata, "timecode", nullptr, 0);
    if (stream.codecpar->codec_tag == MKTAG('t', 'm', 'c', 'd') && timecode) {
      if (muxer == "mp4" || muxer == "mov") {
        return ": written anew by the " + muxer + " muxer from the video's timecode tag (" +
               timecode->value + ")";
      }
      return ": not copied, " + muxer + " cannot hold it (the video keeps its timecode tag)";
    }
    return ": not copied, " + muxer + " cannot hold it";
  }

  AVStream* AddCopy(const AVStream& in) {
    AVStream* out =
        CheckAlloc(avformat_new_stream(output_context_.get(), nullptr), output_, "stream");
    Check(avcodec_parameters_copy(out->codecpar, in.codecpar), output_, "cannot copy a stream");
    out->codecpar->codec_tag = CopiedTag(*output_context_->oformat, *in.codecpar);
    out->time_base = in.time_base;
    out->disposition = in.disposition;
    av_dict_copy(&out->metadata, in.metadata, 0);
    return out;
  }

  void OpenOutputFile() {
    if (!(output_context_->oformat->flags & AVFMT_NOFILE)) {
      Check(avio_open(&output_context_->pb, partial_.c_str(), AVIO_FLAG_WRITE), output_,
            "cannot create the file");
    }
  }

  // --- Frames ---

  int64_t IndexNs(int index) const {
    return av_rescale_q(index, av_inv_q(frame_rate_), kNanoseconds);
  }

  // In the encoder's time base, and always after the previous frame (encoders refuse
  // timestamps that do not increase).
  int64_t EncoderPts(int64_t pts_ns) {
    int64_t pts = av_rescale_q(pts_ns, kNanoseconds, encoder_->time_base);
    if (frames_ > 0 && pts <= last_pts_) {
      if (!moved_pts_noted_) {
        notes_.push_back("video: frame timestamps that did not increase were moved one tick on");
        moved_pts_noted_ = true;
      }
      pts = last_pts_ + 1;
    }
    last_pts_ = pts;
    return pts;
  }

  void FillYuv(const cv::Mat& encoded, int64_t pts) {
    // The encoder may still hold the previous picture.
    Check(av_frame_make_writable(yuv_.get()), output_, "cannot allocate a frame");
    const AVPixelFormat source = encoded.channels() == 3 ? AV_PIX_FMT_BGR24 : AV_PIX_FMT_GRAY8;
    if (!packed_ || packed_->format != source) packed_ = PaddedFrame(source, size_, output_);
    encoded.copyTo(PackedPlane(*packed_, encoded.type()));
    SwsContext* sws = converter_.FromBgr(size_, source, encoder_->pix_fmt, encoder_->colorspace,
                                         encoder_->color_range == AVCOL_RANGE_JPEG);
    if (!sws) throw IoError(output_.string(), "no conversion from BGR to YUV 4:2:0");
    sws_scale(sws, packed_->data, packed_->linesize, 0, size_.height, yuv_->data, yuv_->linesize);
    yuv_->pts = pts;
    yuv_->quality = encoder_->global_quality;  // mpeg4's fixed qscale reads it per frame
  }

  // Sends `frame` (nullptr: the end) and writes every packet the encoder has ready.
  void Encode(const AVFrame* frame) {
    Check(avcodec_send_frame(encoder_.get(), frame), output_, "cannot encode");
    while (true) {
      const int result = avcodec_receive_packet(encoder_.get(), packet_.get());
      if (result == AVERROR(EAGAIN) || result == AVERROR_EOF) return;
      Check(result, output_, "cannot encode");
      if (packet_->duration <= 0) {
        packet_->duration = av_rescale_q(1, av_inv_q(frame_rate_), encoder_->time_base);
      }
      av_packet_rescale_ts(packet_.get(), encoder_->time_base, video_out_->time_base);
      packet_->stream_index = video_out_->index;
      Check(av_interleaved_write_frame(output_context_.get(), packet_.get()), output_,
            "cannot write");
    }
  }

  // --- Copied streams ---

  // Copies the input's audio and data packets that start before `end_ns` (on the video's
  // clock), in the file's order. While frames keep coming, the first packet past it waits in
  // pending_ for a later frame. At the end (`last`), reading goes on, dropping what lies past,
  // until every copied stream has passed `end_ns`: a sparse track is stored after the sound it
  // covers (GoPro's gpmd, a packet a second, follows its second of audio and video).
  void CopyPacketsBefore(int64_t end_ns, bool last) {
    while (NextPending()) {
      const int index = pending_->stream_index;
      AVStream* out = copied_[index];
      if (out && PacketNs(*pending_) >= end_ns) {
        if (!last) return;
        passed_end_[index] = true;
      } else if (out) {
        WriteCopied(*out);
      }
      av_packet_unref(pending_.get());
      have_pending_ = false;
      if (last && EveryCopiedStreamPassed()) return;
    }
  }

  // Whether pending_ holds a packet, reading the next one if needed; false at the input's end.
  bool NextPending() {
    if (have_pending_) return true;
    if (input_done_) return false;
    const int read = av_read_frame(input_.get(), pending_.get());
    if (read == AVERROR_EOF) {
      input_done_ = true;
      return false;
    }
    Check(read, input_->url, "cannot read the streams to copy");
    have_pending_ = true;
    return true;
  }

  bool EveryCopiedStreamPassed() const {
    for (std::size_t i = 0; i < copied_.size(); ++i) {
      if (copied_[i] && !passed_end_[i]) return false;
    }
    return true;
  }

  int64_t PacketNs(const AVPacket& packet) const {
    const int64_t ts = packet.dts != AV_NOPTS_VALUE ? packet.dts : packet.pts;
    if (ts == AV_NOPTS_VALUE) return std::numeric_limits<int64_t>::min();  // goes with the frame
    return av_rescale_q(ts, input_->streams[packet.stream_index]->time_base, kNanoseconds) -
           origin_ns_;
  }

  // Shifted by the video's start like the frames' pts_ns, so sound stays in sync.
  void WriteCopied(AVStream& out) {
    const AVRational in_base = input_->streams[pending_->stream_index]->time_base;
    const int64_t shift = av_rescale_q(origin_ns_, kNanoseconds, in_base);
    if (pending_->pts != AV_NOPTS_VALUE) pending_->pts -= shift;
    if (pending_->dts != AV_NOPTS_VALUE) pending_->dts -= shift;
    av_packet_rescale_ts(pending_.get(), in_base, out.time_base);
    pending_->stream_index = out.index;
    pending_->pos = -1;
    Check(av_interleaved_write_frame(output_context_.get(), pending_.get()), output_,
          "cannot write a copied packet");
  }

  std::filesystem::path output_;
  PartialFile partial_;  // declared before output_context_, so removed after it is closed
  InputPtr input_;
  AVStream* input_video_ = nullptr;
  cv::Size size_;
  AVRational frame_rate_{0, 1};
  int64_t origin_ns_ = 0;
  OutputPtr output_context_;
  CodecPtr encoder_;
  AVStream* video_out_ = nullptr;
  std::vector<AVStream*> copied_;  // by input stream index; nullptr: not copied
  std::vector<bool> passed_end_;   // by input stream index: a packet past the last frame seen
  FramePtr packed_, yuv_;          // the frame as given (padded for swscale), and as encoded
  PacketPtr packet_, pending_;
  Converter converter_;
  bool have_pending_ = false, input_done_ = false;
  int frames_ = 0;
  int64_t last_pts_ = 0, end_ns_ = 0;
  bool moved_pts_noted_ = false, committed_ = false;
  std::vector<std::string> notes_;
};

// Brands of still images in ISO media files: HEIF/HEIC, AVIF, Canon CR3.
bool IsStillImageBrand(const std::string& brand) {
  for (const char* still : {"heic", "heix", "heim", "heis", "mif1", "avif", "crx "}) {
    if (brand == still) return true;
  }
  return false;
}

}  // namespace

bool IsVideoFile(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::array<char, 12> head{};
  if (!file.read(head.data(), head.size())) return false;
  const auto byte = [&](int i) { return static_cast<unsigned char>(head[i]); };
  if (byte(0) == 0x1A && byte(1) == 0x45 && byte(2) == 0xDF && byte(3) == 0xA3) return true;
  return std::memcmp(head.data() + 4, "ftyp", 4) == 0 &&
         !IsStillImageBrand(std::string(head.data() + 8, 4));
}

VideoFileInfo ProbeVideoFile(const std::filesystem::path& path) {
  const InputPtr input = OpenInput(path);
  const AVStream& video = *VideoStream(*input, path);
  VideoFileInfo info;
  info.width = video.codecpar->width;
  info.height = video.codecpar->height;
  info.frames = FrameCount(*input, video);
  info.frame_rate_hz = av_q2d(FrameRate(video));
  info.duration_ns = DurationNs(*input, video);
  for (unsigned i = 0; i < input->nb_streams; ++i) {
    info.has_audio |= input->streams[i]->codecpar->codec_type == AVMEDIA_TYPE_AUDIO;
  }
  return info;
}

std::unique_ptr<FrameSource> OpenVideoFile(const std::filesystem::path& path) {
  return std::make_unique<VideoFileSource>(path);
}

std::unique_ptr<VideoFileSink> CreateVideoFileSink(const std::filesystem::path& output,
                                                   const std::filesystem::path& input,
                                                   const VideoFileSinkOptions& options) {
  return std::make_unique<VideoFileSinkImpl>(output, input, options);
}

}  // namespace unshake
