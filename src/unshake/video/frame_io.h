// Frames in and out of the video job: a printf pattern of image files (frame%03d.png) or a
// video file (video_file.h). Frames stream: a source hands out one frame at a time, a sink
// takes one at a time, and nothing reaches the output's name until the sink is committed, so an
// error or Ctrl-C leaves no partial output.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace unshake {

struct VideoFrame {
  cv::Mat linear;       // CV_32FC3 (or C1), linear light
  cv::Mat encoded;      // the frame as stored (8-bit sRGB, BGR or grey): the pass-through output
  int index = 0;        // 0-based position in the input
  int64_t pts_ns = -1;  // container time, < 0 where the input has none
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual int frame_count() const = 0;
  virtual cv::Size frame_size() const = 0;
  virtual double frame_rate_hz() const = 0;  // 0 where unknown (an image pattern)
  // The next frame, or false at the end. Throws IoError for an unreadable frame.
  virtual bool Read(VideoFrame& frame) = 0;
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // `frame.encoded` is written where it is set and `frame.linear` is empty (pass-through);
  // otherwise `frame.linear` is encoded.
  virtual void Write(const VideoFrame& frame) = 0;
  // Moves every output into place. Without it (an error, a signal) the destructor removes what
  // was written.
  virtual void Commit() = 0;
};

// Whether `path` is a printf pattern (holds a %d conversion such as %03d).
bool IsFramePattern(const std::string& path);

// The file of frame `number` of a pattern.
std::filesystem::path PatternPath(const std::string& pattern, int number);

// Frames frame%03d.png... numbered from 0 (or from 1 where 0 is absent), up to the first missing
// number. Throws IoError if none exists, a frame differs in size, or the pattern is malformed.
std::unique_ptr<FrameSource> OpenFramePattern(const std::string& pattern);
// The number the first frame of the pattern carries (0 or 1).
int FirstPatternNumber(const std::string& pattern);

// Writes frame i of the input as number first_number + i of `pattern` (8-bit, the extension's
// format), each to a temporary that Commit renames.
std::unique_ptr<FrameSink> CreatePatternSink(const std::string& pattern, int first_number);

// Frames held in memory (tests, benchmarks): linear frames; `encoded` is their 8-bit encoding.
std::unique_ptr<FrameSource> MemoryFrameSource(std::vector<cv::Mat> linear_frames);
// Keeps what is written, as linear frames (a pass-through decoded back).
class MemoryFrameSink : public FrameSink {
 public:
  void Write(const VideoFrame& frame) override;
  void Commit() override {}
  std::vector<cv::Mat> frames;
  std::vector<bool> passed_through;
};

}  // namespace unshake
