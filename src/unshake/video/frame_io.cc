#include "unshake/video/frame_io.h"

#include <cstdio>
#include <regex>

#include "unshake/image/codecs.h"
#include "unshake/image/color.h"
#include "unshake/image/image_io.h"
#include "unshake/util/atomic_file.h"
#include "unshake/util/errors.h"

namespace unshake {

namespace {

// One %d conversion with optional zero padding and width, and nothing else printf would read.
const std::regex kPattern(R"(^([^%]|%%)*%0?[0-9]?d([^%]|%%)*$)");

constexpr int kMaxFrames = 1000000;

class PatternSource : public FrameSource {
 public:
  PatternSource(std::string pattern, int first, int count, cv::Size size)
      : pattern_(std::move(pattern)), first_(first), count_(count), size_(size) {}
  int frame_count() const override { return count_; }
  cv::Size frame_size() const override { return size_; }
  double frame_rate_hz() const override { return 0; }
  bool Read(VideoFrame& frame) override {
    if (next_ >= count_) return false;
    const std::filesystem::path path = PatternPath(pattern_, first_ + next_);
    frame.encoded = ReadEncodedImage(path);
    if (frame.encoded.size() != size_) {
      throw IoError(path.string(), "frame size differs from the first frame's");
    }
    frame.linear = EncodedToLinear(frame.encoded);
    frame.index = next_++;
    frame.pts_ns = -1;
    return true;
  }

 private:
  std::string pattern_;
  int first_, count_;
  cv::Size size_;
  int next_ = 0;
};

class PatternSink : public FrameSink {
 public:
  PatternSink(std::string pattern, int first) : pattern_(std::move(pattern)), first_(first) {}
  ~PatternSink() override {
    if (committed_) return;
    std::error_code ignored;
    for (const auto& [temp, final_path] : written_) std::filesystem::remove(temp, ignored);
  }
  void Write(const VideoFrame& frame) override {
    const std::filesystem::path path = PatternPath(pattern_, first_ + frame.index);
    const ImageFormat format = FormatFromExtension(path);
    std::filesystem::path temp = path;
    temp += ".unshake-partial";
    written_.emplace_back(temp, path);
    if (frame.linear.empty()) {
      WriteEncodedImage(temp, frame.encoded, format);
    } else {
      WriteEncodedImage(temp, EncodeForWriting(frame.linear, {}), format);
    }
  }
  void Commit() override {
    for (const auto& [temp, final_path] : written_) RequireReplaceableOutput(final_path);
    for (const auto& [temp, final_path] : written_) {
      std::error_code error;
      std::filesystem::rename(temp, final_path, error);
      if (error)
        throw IoError(final_path.string(), "cannot move the frame into place: " + error.message());
    }
    committed_ = true;
  }

 private:
  std::string pattern_;
  int first_;
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> written_;
  bool committed_ = false;
};

}  // namespace

bool IsFramePattern(const std::string& path) { return std::regex_match(path, kPattern); }

std::filesystem::path PatternPath(const std::string& pattern, int number) {
  if (!IsFramePattern(pattern))
    throw IoError(pattern, "not a frame pattern (one %d, e.g. frame%03d.png)");
  std::vector<char> buffer(pattern.size() + 32);
  std::snprintf(buffer.data(), buffer.size(), pattern.c_str(), number);
  return std::filesystem::path(buffer.data());
}

int FirstPatternNumber(const std::string& pattern) {
  for (int first : {0, 1}) {
    if (std::filesystem::exists(PatternPath(pattern, first))) return first;
  }
  throw IoError(pattern, "no frame " + PatternPath(pattern, 0).string() + " (or numbered 1)");
}

std::unique_ptr<FrameSource> OpenFramePattern(const std::string& pattern) {
  const int first = FirstPatternNumber(pattern);
  int count = 0;
  while (count < kMaxFrames && std::filesystem::exists(PatternPath(pattern, first + count)))
    ++count;
  const cv::Mat probe = ReadEncodedImage(PatternPath(pattern, first));
  return std::make_unique<PatternSource>(pattern, first, count, probe.size());
}

std::unique_ptr<FrameSink> CreatePatternSink(const std::string& pattern, int first_number) {
  if (!IsFramePattern(pattern))
    throw IoError(pattern, "not a frame pattern (one %d, e.g. out%03d.png)");
  const std::filesystem::path first = PatternPath(pattern, first_number);
  FormatFromExtension(first);
  const std::filesystem::path dir = first.parent_path().empty() ? "." : first.parent_path();
  if (!std::filesystem::is_directory(dir))
    throw IoError(first.string(), "its folder does not exist");
  return std::make_unique<PatternSink>(pattern, first_number);
}

namespace {
class MemorySource : public FrameSource {
 public:
  explicit MemorySource(std::vector<cv::Mat> frames) : frames_(std::move(frames)) {
    Require(!frames_.empty(), "memory frames: none");
  }
  int frame_count() const override { return static_cast<int>(frames_.size()); }
  cv::Size frame_size() const override { return frames_[0].size(); }
  double frame_rate_hz() const override { return 0; }
  bool Read(VideoFrame& frame) override {
    if (next_ >= frames_.size()) return false;
    frame.encoded = EncodeForWriting(frames_[next_], {});
    frame.linear = EncodedToLinear(frame.encoded);
    frame.index = static_cast<int>(next_++);
    return true;
  }

 private:
  std::vector<cv::Mat> frames_;
  std::size_t next_ = 0;
};
}  // namespace

std::unique_ptr<FrameSource> MemoryFrameSource(std::vector<cv::Mat> linear_frames) {
  return std::make_unique<MemorySource>(std::move(linear_frames));
}

void MemoryFrameSink::Write(const VideoFrame& frame) {
  passed_through.push_back(frame.linear.empty());
  frames.push_back(frame.linear.empty() ? EncodedToLinear(frame.encoded)
                                        : QuantizeLikeFile(frame.linear));
}

}  // namespace unshake
