// Video files on the GoPro samples in the shared data (skipped where it is absent): probing,
// decoding every frame in order, and a write → read round trip that must keep the count, size,
// rate, timestamps and audio, look the same (PSNR), and leave nothing behind uncommitted.
#include "unshake/video/video_file.h"

#include <gtest/gtest.h>

extern "C" {
#include <libavformat/avformat.h>
}

#include <fstream>

#include "unshake/image/metrics.h"
#include "unshake/testing/test_data.h"
#include "unshake/util/errors.h"

namespace unshake {
namespace {

// An empty folder of its own for each test.
std::filesystem::path TempDir() {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir =
      std::filesystem::temp_directory_path() / "unshake_video_file_test" / test->name();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Up to `limit` frames from the start, so a round trip need not decode the whole clip.
std::vector<VideoFrame> ReadFrames(FrameSource& source, int limit) {
  std::vector<VideoFrame> frames;
  VideoFrame frame;
  while (static_cast<int>(frames.size()) < limit && source.Read(frame)) frames.push_back(frame);
  return frames;
}

void WriteBytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// The sample count of the stream tagged `tag` as the container stores it; -1 where none is.
int64_t SamplesOfTrack(const std::filesystem::path& path, uint32_t tag) {
  AVFormatContext* input = nullptr;
  if (avformat_open_input(&input, path.c_str(), nullptr, nullptr) < 0) return -1;
  int64_t samples = -1;
  for (unsigned i = 0; i < input->nb_streams; ++i) {
    if (input->streams[i]->codecpar->codec_tag == tag) samples = input->streams[i]->nb_frames;
  }
  avformat_close_input(&input);
  return samples;
}

bool NotesMention(const VideoFileSink& sink, const std::string& word) {
  for (const std::string& note : sink.notes()) {
    if (note.find(word) != std::string::npos) return true;
  }
  return false;
}

TEST(VideoFileTest, ProbeGivesTheGoProClipsLayout) {
  UNSHAKE_REQUIRE_DATA(karma, "gopro_gpmf/karma.mp4");
  UNSHAKE_REQUIRE_DATA(max, "gopro_gpmf/max-heromode.mp4");
  const VideoFileInfo k = ProbeVideoFile(karma);
  EXPECT_EQ(k.width, 854);
  EXPECT_EQ(k.height, 480);
  EXPECT_EQ(k.frames, 362);
  EXPECT_NEAR(k.frame_rate_hz, 30000.0 / 1001, 1e-9);
  EXPECT_NEAR(k.duration_ns * 1e-9, 362 / k.frame_rate_hz, 1e-3);  // 12.08 s
  EXPECT_TRUE(k.has_audio);
  const VideoFileInfo m = ProbeVideoFile(max);
  EXPECT_GE(m.width, 320);
  EXPECT_LE(m.width, 8192);
  EXPECT_GE(m.height, 240);
  EXPECT_LE(m.height, 8192);
  EXPECT_GT(m.frames, 0);
  EXPECT_GT(m.frame_rate_hz, 0);
  EXPECT_GT(m.duration_ns, 0);
  EXPECT_TRUE(m.has_audio);
}

TEST(VideoFileTest, DecodesEveryFrameInOrder) {
  UNSHAKE_REQUIRE_DATA(karma, "gopro_gpmf/karma.mp4");
  const auto source = OpenVideoFile(karma);
  EXPECT_EQ(source->frame_count(), 362);
  EXPECT_EQ(source->frame_size(), cv::Size(854, 480));
  EXPECT_NEAR(source->frame_rate_hz(), 30000.0 / 1001, 1e-9);
  VideoFrame frame;
  int count = 0;
  int64_t previous_pts = -1;
  while (source->Read(frame)) {
    ASSERT_EQ(frame.index, count);
    ASSERT_EQ(frame.encoded.type(), CV_8UC3);
    ASSERT_EQ(frame.linear.type(), CV_32FC3);
    ASSERT_EQ(frame.linear.size(), source->frame_size());
    ASSERT_GT(frame.pts_ns, previous_pts) << "frame " << count;
    previous_pts = frame.pts_ns;
    ++count;
  }
  EXPECT_EQ(count, source->frame_count());
  // A constant 29.97 Hz from 0: the last frame at 361 frame periods.
  EXPECT_NEAR(previous_pts * 1e-9, (count - 1) / source->frame_rate_hz(), 1e-4);
  EXPECT_FALSE(source->Read(frame));  // and the end stays the end
}

// Writes `frames` (the first half passed through, the rest from `linear`) and commits.
std::unique_ptr<VideoFileSink> WriteClip(const std::filesystem::path& output,
                                         const std::filesystem::path& input,
                                         const std::vector<VideoFrame>& frames,
                                         const VideoFileSinkOptions& options = {}) {
  auto sink = CreateVideoFileSink(output, input, options);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    VideoFrame frame = frames[i];
    if (i < frames.size() / 2) frame.linear.release();
    sink->Write(frame);
  }
  sink->Commit();
  return sink;
}

// Reads `output` back and compares it with `original`, frame by frame.
void ExpectSameClip(const std::filesystem::path& output, const std::filesystem::path& input,
                    const std::vector<VideoFrame>& original, double min_psnr_db) {
  const VideoFileInfo in = ProbeVideoFile(input);
  const VideoFileInfo out = ProbeVideoFile(output);
  EXPECT_EQ(out.has_audio, in.has_audio);
  const auto reread = OpenVideoFile(output);
  EXPECT_EQ(reread->frame_size(), cv::Size(in.width, in.height));
  EXPECT_NEAR(reread->frame_rate_hz(), in.frame_rate_hz, 1e-3 * in.frame_rate_hz);
  EXPECT_EQ(reread->frame_count(), static_cast<int>(original.size()));
  const std::vector<VideoFrame> frames = ReadFrames(*reread, 1000);
  ASSERT_EQ(frames.size(), original.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_NEAR(frames[i].pts_ns, original[i].pts_ns, 1e6) << "frame " << i;  // within 1 ms
    EXPECT_GT(Psnr(original[i].linear, frames[i].linear), min_psnr_db) << "frame " << i;
  }
}

TEST(VideoFileTest, RoundTripKeepsFramesTimestampsAndAudio) {
  UNSHAKE_REQUIRE_DATA(max, "gopro_gpmf/max-heromode.mp4");
  const auto source = OpenVideoFile(max);
  const std::vector<VideoFrame> original = ReadFrames(*source, 10);
  ASSERT_EQ(original.size(), 10u);
  const auto output = TempDir() / "out.mp4";
  const auto sink = WriteClip(output, max, original);
  ASSERT_TRUE(std::filesystem::exists(output));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(output.parent_path()), {}), 1);
  // The GoPro sensor track fits an MP4: its first packet (stored after its second of sound)
  // covers the 10 frames.
  EXPECT_FALSE(NotesMention(*sink, "gpmd"));
  EXPECT_EQ(SamplesOfTrack(output, MKTAG('g', 'p', 'm', 'd')), 1);
  EXPECT_FALSE(NotesMention(*sink, "libx264"));
  ExpectSameClip(output, max, original, 35);
}

// Matroska stores no frame count (it is estimated) and no data streams; MOV takes gpmd only
// by its tag, not its codec.
TEST(VideoFileTest, MkvAndMovWithTheMpeg4FallbackRoundTripToo) {
  UNSHAKE_REQUIRE_DATA(karma, "gopro_gpmf/karma.mp4");
  const auto source = OpenVideoFile(karma);
  const std::vector<VideoFrame> original = ReadFrames(*source, 8);
  const auto dir = TempDir();
  const auto mkv = WriteClip(dir / "out.mkv", karma, original);
  EXPECT_TRUE(NotesMention(*mkv, "gpmd"));
  ExpectSameClip(dir / "out.mkv", karma, original, 35);
  const auto mov = WriteClip(dir / "out.mov", karma, original, {.encoder = "mpeg4"});
  EXPECT_FALSE(NotesMention(*mov, "gpmd"));
  EXPECT_EQ(SamplesOfTrack(dir / "out.mov", MKTAG('g', 'p', 'm', 'd')), 1);
  ExpectSameClip(dir / "out.mov", karma, original, 35);
}

TEST(VideoFileTest, SinkWithoutCommitLeavesNoFile) {
  UNSHAKE_REQUIRE_DATA(karma, "gopro_gpmf/karma.mp4");
  const auto source = OpenVideoFile(karma);
  const std::vector<VideoFrame> frames = ReadFrames(*source, 3);
  const auto dir = TempDir();
  {
    const auto sink = CreateVideoFileSink(dir / "out.mp4", karma, {});
    for (const VideoFrame& frame : frames) sink->Write(frame);
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

// Frames from an image pattern have no container time: they are placed at index / rate.
TEST(VideoFileTest, FramesWithoutTimestampsGoAtIndexOverRate) {
  UNSHAKE_REQUIRE_DATA(karma, "gopro_gpmf/karma.mp4");
  const auto source = OpenVideoFile(karma);
  std::vector<VideoFrame> frames = ReadFrames(*source, 3);
  for (VideoFrame& frame : frames) frame.pts_ns = -1;
  const auto output = TempDir() / "out.mp4";
  WriteClip(output, karma, frames);
  const auto reread = OpenVideoFile(output);
  const std::vector<VideoFrame> back = ReadFrames(*reread, 10);
  ASSERT_EQ(back.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(back[i].pts_ns, i * 1001e9 / 30000, 1e3);
}

TEST(VideoFileTest, BadInputsThrowClearErrors) {
  UNSHAKE_REQUIRE_DATA(karma, "gopro_gpmf/karma.mp4");
  const auto dir = TempDir();
  WriteBytes(dir / "text.mp4", "not a video at all, only words");
  EXPECT_THROW(OpenVideoFile(dir / "text.mp4"), IoError);
  EXPECT_THROW(ProbeVideoFile(dir / "missing.mp4"), IoError);
  EXPECT_THROW(CreateVideoFileSink(dir / "out.unknownext", karma, {}), IoError);
  EXPECT_THROW(CreateVideoFileSink(dir / "no_such_folder" / "out.mp4", karma, {}), IoError);
  // WAV holds one audio stream: the muxer refuses once the temporary exists, which must go.
  EXPECT_THROW(CreateVideoFileSink(dir / "out.wav", karma, {}), IoError);
  EXPECT_FALSE(std::filesystem::exists(dir / "out.unshake-partial.wav"));
  const auto sink = CreateVideoFileSink(dir / "out.mp4", karma, {});
  VideoFrame small;
  small.encoded = cv::Mat(16, 16, CV_8UC3, cv::Scalar::all(128));
  EXPECT_THROW(sink->Write(small), std::invalid_argument);
  EXPECT_THROW(sink->Commit(), std::invalid_argument);  // nothing written
}

TEST(VideoFileTest, IsVideoFileReadsTheFirstBytes) {
  UNSHAKE_REQUIRE_DATA(karma, "gopro_gpmf/karma.mp4");
  const auto dir = TempDir();
  EXPECT_TRUE(IsVideoFile(karma));
  std::filesystem::copy_file(karma, dir / "clip.bin");
  EXPECT_TRUE(IsVideoFile(dir / "clip.bin"));
  WriteBytes(dir / "matroska", std::string("\x1A\x45\xDF\xA3\x9F\x42\x86\x81\x01", 9) + "...");
  EXPECT_TRUE(IsVideoFile(dir / "matroska"));
  WriteBytes(dir / "photo.mp4", std::string("\0\0\0\x18", 4) + "ftypheic\0\0\0\0mif1heic");
  EXPECT_FALSE(IsVideoFile(dir / "photo.mp4"));
  WriteBytes(dir / "text.mp4", "not a video at all");
  EXPECT_FALSE(IsVideoFile(dir / "text.mp4"));
  EXPECT_FALSE(IsVideoFile(dir / "missing.mp4"));
}

}  // namespace
}  // namespace unshake
