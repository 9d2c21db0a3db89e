// Video files (MP4, MOV, MKV: whatever Debian's FFmpeg decodes) as a FrameSource and a
// FrameSink, through libavformat, libavcodec and libswscale. A deblurred clip should be the
// input with sharper frames and nothing else changed: the sink keeps the input's size, frame
// rate and every frame's timestamp, and copies its audio (and the data tracks the container
// can hold, such as GoPro's gpmd sensor track) packet by packet instead of re-encoding them.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "unshake/video/frame_io.h"

namespace unshake {

// Whether the file's first bytes are those of an ISO media file (an `ftyp` box at offset 4:
// MP4, MOV, 3GP) or of Matroska/WebM (the EBML magic 1A 45 DF A3), whatever its extension.
// HEIF/AVIF photos and Canon CR3 raws also start with `ftyp`; their brands are not videos.
// False for a file that cannot be read.
bool IsVideoFile(const std::filesystem::path& path);

struct VideoFileInfo {
  int width = 0, height = 0;  // of the first video stream
  int frames = 0;             // as OpenVideoFile's frame_count()
  double frame_rate_hz = 0;   // the stream's average frame rate
  int64_t duration_ns = 0;    // of the video stream (the container's where it has none)
  bool has_audio = false;     // any audio stream, not only one beside the video
};

// The container's view of the file, without decoding a frame. Throws IoError if it cannot be
// opened or has no video stream.
VideoFileInfo ProbeVideoFile(const std::filesystem::path& path);

// Decodes the first video stream into VideoFrame{linear: CV_32FC3 linear light BGR,
// encoded: CV_8UC3 sRGB BGR as decoded, index: 0-based, pts_ns: presentation time from the
// stream's start, from the container}. frame_count() is the stream's frame count where the
// container stores one (MP4, MOV), else duration × frame rate rounded (MKV): an estimate, so
// Read may end a frame early or late there. Throws IoError if the file cannot be opened, has
// no video stream, no decoder for it, or a side over 16384 px or over 100 megapixels; Read
// throws IoError for a frame that cannot be decoded or whose size differs from the stream's.
std::unique_ptr<FrameSource> OpenVideoFile(const std::filesystem::path& path);

struct VideoFileSinkOptions {
  int crf = 18;  // libx264's constant rate factor: 18 is visually lossless
  // "" picks libx264 where this FFmpeg has it, else mpeg4; "libx264" or "mpeg4" insist.
  std::string encoder;
};

// A FrameSink that also says what it could not keep as it was.
class VideoFileSink : public FrameSink {
 public:
  // One line per thing the output leaves out or does differently from the input: a fallback
  // encoder, a stream the container cannot hold, a frame timestamp moved to keep order.
  virtual const std::vector<std::string>& notes() const = 0;
};

// Writes frames, in order, as the video stream of `output`, whose container comes from its
// extension; `input` is the video file the frames come from. The output keeps the input's size,
// frame rate, colour tags and rotation, each frame's pts_ns (or index / frame rate where it is
// < 0), and copies the input's audio and data streams the container can hold, up to the end of
// the last frame written (so a prefix of the frames gets the matching prefix of the sound).
// Frames are encoded with libx264 (options.crf, preset veryfast) or, where this FFmpeg lacks
// it, mpeg4 at qscale 2. Everything goes to a temporary beside `output` (same extension) that
// Commit finishes and renames onto `output`; without Commit the destructor removes it. Throws
// IoError where the input cannot be read or the output cannot be created or written, and
// std::invalid_argument for a frame of another size than the input's.
std::unique_ptr<VideoFileSink> CreateVideoFileSink(const std::filesystem::path& output,
                                                   const std::filesystem::path& input,
                                                   const VideoFileSinkOptions& options = {});

}  // namespace unshake
