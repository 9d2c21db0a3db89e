// Hostile inputs through the command-line tool (issue 16), one test per class of failure the
// battery (tests/hostile/battery.sh) found: each must end in exit 2 with one printable line,
// no output file and its inputs unchanged, where it used to crash, abort, exhaust memory or
// leave a partial output.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "tool_run.h"

namespace {

namespace fs = std::filesystem;

using unshake::e2e::RunTool;
using unshake::e2e::Slurp;
using unshake::e2e::ToolRun;

// A little-endian one-strip TIFF of `pixels` (bits per sample `bits`, sample format `format`).
std::string Tiff(uint32_t width, uint32_t height, uint16_t bits, uint16_t format,
                 const std::string& pixels) {
  std::string out = "II*";
  out += '\0';
  auto u16 = [&](uint16_t v) { out.append(reinterpret_cast<const char*>(&v), 2); };
  auto u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  const uint32_t data_at = 8, ifd_at = 8 + static_cast<uint32_t>((pixels.size() + 1) / 2 * 2);
  u32(ifd_at);
  out += pixels;
  out.resize(ifd_at, '\0');
  struct Tag {
    uint16_t tag, type;
    uint32_t value;
  };
  const std::vector<Tag> tags = {
      {256, 4, width}, {257, 4, height}, {258, 3, bits},
      {259, 3, 1},     {262, 3, 1},      {273, 4, data_at},
      {277, 3, 1},     {278, 4, height}, {279, 4, static_cast<uint32_t>(pixels.size())},
      {339, 3, format}};
  u16(static_cast<uint16_t>(tags.size()));
  for (const Tag& t : tags) {
    u16(t.tag);
    u16(t.type);
    u32(1);
    if (t.type == 3) {
      u16(static_cast<uint16_t>(t.value));
      u16(0);
    } else {
      u32(t.value);
    }
  }
  u32(0);
  return out;
}

class HostileInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("unshake_hostile_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::string log = "t,gx,gy,gz\n";
    for (int i = 0; i <= 200; ++i) log += std::to_string(10.0 + i * 0.005) + ",0.1,0.2,0.05\n";
    imu_ = Write("imu.csv", log);
    camera_ = Write("camera.json", R"({"width": 64, "height": 48, "fx": 60})");
    kernel_ = Write("kernel.csv", "1,2,1\n2,4,2\n1,2,1\n");
    photo_ = MakePhoto("photo.png", [](int i) { return i * 37 % 256; });
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A 64x48 photo of value(i) at pixel i, blurred by `simulate` with the set-up's motion.
  std::string MakePhoto(const std::string& name, int (*value)(int)) {
    std::string pgm = "P2 64 48 255\n";
    for (int i = 0; i < 64 * 48; ++i) pgm += std::to_string(value(i)) + " ";
    const std::string sharp = Write(name + ".pgm", pgm), photo = (dir_ / name).string();
    const ToolRun r = RunTool("simulate " + sharp + " -o " + photo + Motion());
    EXPECT_EQ(r.status, 0) << r.err;
    return photo;
  }

  std::string Motion(const std::string& imu = "", const std::string& camera = "") const {
    return " --imu " + (imu.empty() ? imu_ : imu) + " --camera " +
           (camera.empty() ? camera_ : camera) + " --exposure-start 10.2 --exposure 0.05";
  }

  std::string Write(const std::string& name, const std::string& bytes) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p.string();
  }

  // Exit 2, one printable line of at most ~220 characters mentioning `needle`, none of
  // `outputs` written, no temporaries left, and `inputs` byte for byte as they were.
  void ExpectRefused(const std::string& args, const std::string& needle,
                     const std::vector<fs::path>& outputs,
                     const std::vector<std::string>& inputs = {}) {
    std::vector<std::string> before;
    for (const auto& in : inputs) before.push_back(Slurp(in));
    const ToolRun r = RunTool(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("unshake: error: ", 0), 0u) << r.err;
    EXPECT_LE(r.err.size(), 220u) << r.err.substr(0, 300);
    for (std::size_t i = 0; i + 1 < r.err.size(); ++i) {
      const auto c = static_cast<unsigned char>(r.err[i]);
      EXPECT_TRUE(c >= 0x20 && c < 0x7f) << "byte " << int(c) << " at " << i << ": " << r.err;
    }
    EXPECT_NE(r.err.find(needle), std::string::npos)
        << "expected \"" << needle << "\" in " << r.err;
    for (const auto& out : outputs) EXPECT_FALSE(fs::is_regular_file(out)) << out;
    for (const auto& e : fs::directory_iterator(dir_)) {
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    }
    for (std::size_t i = 0; i < inputs.size(); ++i)
      EXPECT_EQ(Slurp(inputs[i]), before[i]) << inputs[i];
  }

  std::string Out() const { return (dir_ / "out.png").string(); }

  fs::path dir_;
  std::string imu_, camera_, kernel_, photo_;
};

// Absurd rates, focal lengths and biases used to segfault or abort in the kernel field.
TEST_F(HostileInputs, AbsurdMotionIsRefusedBeforeAnyKernel) {
  std::string huge = "t,gx,gy,gz\n", fast = huge;
  for (int i = 0; i <= 200; ++i) {
    huge += std::to_string(10.0 + i * 0.005) + ",1e308,0,0\n";
    fast += std::to_string(10.0 + i * 0.005) + ",1e5,0,0\n";
  }
  const std::string photo = "photo " + photo_ + " -o " + Out();
  ExpectRefused(photo + Motion(Write("huge.csv", huge)),
                "is 1e+308 rad/s, outside [-100, 100] rad/s", {Out()});
  // 1e5 rad/s is no gyro's reading: refused by the log's rate limit, with the range.
  ExpectRefused(photo + Motion(Write("fast.csv", fast)), "outside [-100, 100] rad/s", {Out()});
  const std::string fx = Write("fx.json", R"({"width": 64, "height": 48, "fx": 1e12})");
  ExpectRefused(photo + Motion("", fx), "px", {Out()});
  ExpectRefused(photo + Motion() + " --gyro-bias 1e3,0,0", "over the limit", {Out()});
  ExpectRefused(photo + Motion() + " --depth 1 --rotation-centre 1e6,0,0", "px", {Out()});
  const fs::path kernels = dir_ / "k.png";
  ExpectRefused("kernels -o " + kernels.string() + Motion(Write("fast2.csv", fast)),
                "outside [-100, 100] rad/s", {kernels});
}

// A depth of 1e300 m was accepted as a scene depth (for `photo` and `kernels`); a depth is in
// (0, 1e6] m, and a farther scene is the default (no --depth).
TEST_F(HostileInputs, DepthOutsideItsPhysicalRangeIsRefused) {
  const std::string centre = " --rotation-centre 0,0.05,-0.25";
  const std::string photo = "photo " + photo_ + " -o " + Out() + Motion();
  ExpectRefused(photo + " --depth 1e300" + centre, "--depth 1e+300 m is outside (0, 1e+06] m",
                {Out()});
  ExpectRefused(photo + " --depth inf" + centre, "outside (0, 1e+06] m", {Out()});
  ExpectRefused(photo + " --depth 0" + centre, "outside (0, 1e+06] m", {Out()});
  const fs::path kernels = dir_ / "k.png";
  ExpectRefused("kernels -o " + kernels.string() + Motion() + " --depth 2e6" + centre,
                "--depth 2e+06 m is outside", {kernels});
  const std::string grid = Write("far.csv", "1,1\n1,1e300\n");
  ExpectRefused(photo + " --depth-grid " + grid + centre, "far.csv:2: depths must be in (0, 1e6] m",
                {Out()}, {grid});
  EXPECT_EQ(RunTool(photo + " --depth 1e6" + centre).status, 0);
}

// A nanosecond time typed as seconds (DeepGyro's 767767659000) overflowed the clock arithmetic
// and walked past the log's end (segfault). The timing check refuses it first (the log's span
// and the nanosecond guess); CameraMotion::FromGyro's own range check stays behind it.
TEST_F(HostileInputs, ExposureTimeOutOfTheClocksRangeIsRefused) {
  const std::string camera =
      Write("offset.json", R"({"width": 64, "height": 48, "fx": 60, "time_offset_s": 0.02})");
  ExpectRefused("photo " + photo_ + " -o " + Out() + " --imu " + imu_ + " --camera " + camera +
                    " --exposure-start 767767659000 --exposure 0.05",
                "outside the log", {Out()});
}

// /dev/zero as a log or a depth grid never ends: it took 2.1 GB before being refused. A device
// is not a regular file, and a line over 1 MB is refused before more of it is read.
TEST_F(HostileInputs, EndlessLogsAreRefusedAtOnce) {
  const std::string photo = "photo " + photo_ + " -o " + Out();
  ExpectRefused(photo + Motion("/dev/zero"), "not a regular file", {Out()});
  ExpectRefused(photo + Motion() + " --depth-grid /dev/zero", "not a regular file", {Out()});
  const std::string long_line =
      Write("long.csv", "t,gx,gy,gz\n" + std::string(2 << 20, '1') + "\n");
  ExpectRefused(photo + Motion(long_line), "longer than", {Out()});
}

// A forged header must be refused before its pixels are allocated (a 1-bit TIFF bomb took 6 GB).
TEST_F(HostileInputs, ForgedImageSizeIsRefusedBeforeDecoding) {
  const std::string bomb = Write("bomb.tif", Tiff(200000, 200000, 1, 1, std::string(64, '\0')));
  ExpectRefused("photo " + bomb + " -o " + Out() + Motion(), "over the limit", {Out()}, {bomb});
  ExpectRefused("deconvolve " + bomb + " --kernel " + kernel_ + " -o " + Out(), "over the limit",
                {Out()});
}

// NaN pixels and an infinite regularization used to segfault in the window solver.
TEST_F(HostileInputs, NonFiniteDeconvolutionInputsAreRefused) {
  std::string pixels;
  for (int i = 0; i < 64 * 48; ++i) {
    const float v = i % 7 == 0 ? std::numeric_limits<float>::quiet_NaN() : 0.5f;
    pixels.append(reinterpret_cast<const char*>(&v), 4);
  }
  const std::string nan = Write("nan.tif", Tiff(64, 48, 32, 3, pixels));
  ExpectRefused("deconvolve " + nan + " --kernel " + kernel_ + " -o " + Out(), "NaN", {Out()});
  ExpectRefused(
      "deconvolve " + photo_ + " --kernel " + kernel_ + " -o " + Out() + " --regularization inf",
      "regularization", {Out()});
  // A denormal weight (1e-320) is 0 in the solvers' float: it segfaulted (the second battery).
  ExpectRefused(
      "deconvolve " + photo_ + " --kernel " + kernel_ + " -o " + Out() + " --regularization 1e-320",
      "[1e-12, 1e6]", {Out()});
}

// The restoration's numbers are checked before the guard decides, so a photo the guard leaves
// alone (this one's blur is under a pixel) still refuses them.
TEST_F(HostileInputs, RestorationNumbersAreCheckedEvenWhereNothingIsRestored) {
  ExpectRefused("photo " + photo_ + " -o " + Out() + Motion() + " --noise nan", "NaN", {Out()});
  ExpectRefused("photo " + photo_ + " -o " + Out() + Motion() + " --noise 1e308", "below 0.5",
                {Out()});
}

// Terminal escapes and a 5 MB line from a log are quoted escaped and cut.
TEST_F(HostileInputs, ErrorLinesArePrintableAndShort) {
  const std::string ctrl = Write("ctrl.csv", "t,gx,gy,gz\n10.0,\x01\x1b[2J\x07,0,0\n10.5,0,0,0\n");
  ExpectRefused("photo " + photo_ + " -o " + Out() + Motion(ctrl), "\\x1b", {Out()}, {ctrl});
  const std::string long_line =
      Write("long.csv", "t,gx,gy,gz\n" + std::string(500'000, 'A') + "\n");  // under 1 MB
  ExpectRefused("photo " + photo_ + " -o " + Out() + Motion(long_line), "...", {Out()});
}

// A second output that cannot be written, or that names an input or another output, used to
// fail after the first was written (or overwrite the input).
TEST_F(HostileInputs, OutputsAreAllOrNone) {
  const std::string photo = "photo " + photo_ + " -o " + Out() + Motion();
  fs::create_directories(dir_ / "folder");
  const std::string folder = (dir_ / "folder").string();
  ExpectRefused(photo + " --kernels " + (dir_ / "k.bmp").string(), "extension", {Out()});
  ExpectRefused(photo + " --compare " + (dir_ / "c.gif").string(), "extension", {Out()});
  ExpectRefused(photo + " --report " + folder, "folder", {Out()});
  ExpectRefused(photo + " --report " + (dir_ / "missing" / "r.json").string(), "folder", {Out()});
  ExpectRefused(photo + " --report " + Out(), "two of the outputs", {Out()});
  const std::string grid = Write("depth.csv", "0.5,0.5\n0.5,0.5\n");
  ExpectRefused(
      photo + " --depth-grid " + grid + " --rotation-centre 0,0.05,-0.25 --report " + grid,
      "overwrite the input", {Out()}, {grid});
  const fs::path kernels = dir_ / "k.png";
  ExpectRefused("kernels -o " + kernels.string() + Motion() + " --report " + imu_,
                "overwrite the input", {kernels}, {imu_});
}

// `sequence` wrote its frames before its report failed.
TEST_F(HostileInputs, SequenceWritesAllOrNone) {
  std::string pgm = "P2 256 192 255\n";
  unsigned state = 3;
  for (int i = 0; i < 256 * 192; ++i) {
    state = state * 1103515245u + 12345u;  // texture for the frames' template matching
    pgm += std::to_string((state >> 16) % 256) + " ";
  }
  const std::string sharp = Write("seq.pgm", pgm);
  const std::string camera = Write("seq.json", R"({"width": 256, "height": 192, "fx": 240})");
  std::string frames;
  for (const char* start : {"10.2", "10.4"}) {
    const std::string frame = (dir_ / ("q" + std::string(start) + ".png")).string();
    ASSERT_EQ(RunTool("simulate " + sharp + " -o " + frame + " --imu " + imu_ + " --camera " +
                      camera + " --exposure-start " + start + " --exposure 0.05")
                  .status,
              0);
    frames += " " + frame;
  }
  fs::create_directories(dir_ / "folder");
  const fs::path out = dir_ / "seqout";
  ExpectRefused("sequence" + frames + " -o " + out.string() +
                    " --frame-interval 0.2 --exposure 0.05 --report " + (dir_ / "folder").string(),
                "folder", {out / "q10.2.png", out / "q10.4.png"});
  EXPECT_FALSE(fs::exists(out));
}

// Calibration never ends a job: a photo with nothing to calibrate from (one bright value
// everywhere) is restored with the given values and says why.
TEST_F(HostileInputs, CalibrationThatCannotRunKeepsTheGivenValues) {
  const std::string sky = MakePhoto("sky.png", [](int) { return 255; });
  const fs::path report = dir_ / "report.json";
  const ToolRun r = RunTool("photo " + sky + " -o " + Out() + Motion() + " --calibrate --report " +
                            report.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(Out()));
  EXPECT_NE(r.err.find("calibration skipped"), std::string::npos) << r.err;
  EXPECT_NE(Slurp(report).find("\"skipped\""), std::string::npos) << Slurp(report);
}

// An output that is a device, a FIFO or a socket is refused before any work: the staged output's
// rename would replace it (as root, /dev/null itself), and a FIFO would block the writer.
TEST_F(HostileInputs, OutputsThatAreNoFilesAreRefused) {
  const fs::path fifo = dir_ / "fifo.png";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ExpectRefused("photo " + photo_ + " -o " + fifo.string() + Motion(), "device, pipe or socket", {},
                {photo_});
  ExpectRefused("photo " + photo_ + " -o " + Out() + Motion() + " --report " + fifo.string(),
                "device, pipe or socket", {Out()});
  ExpectRefused("deconvolve " + photo_ + " --kernel " + kernel_ + " -o " + fifo.string(),
                "device, pipe or socket", {});
  EXPECT_TRUE(fs::is_fifo(fifo));
}

// Every allocation from input is refused over the memory budget, which --memory-budget sets:
// a 5 MP photo is over the 4 MP that 0.25 GB decodes.
TEST_F(HostileInputs, MemoryBudgetIsSettable) {
  ExpectRefused("photo " + photo_ + " -o " + Out() + Motion() + " --memory-budget 0",
                "outside [0.25, 1000] GB", {Out()});
  const std::string big = Write("big.pgm", "P5 2500 2000 255\n" + std::string(2500 * 2000, '@'));
  ExpectRefused(
      "deconvolve " + big + " --kernel " + kernel_ + " -o " + Out() + " --memory-budget 0.25",
      "over the limit of 4 MP", {Out()}, {big});
}

}  // namespace
