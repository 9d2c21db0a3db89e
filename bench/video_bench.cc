// The video job on simulated walking clips (sim/video_sim.h: a real phone gyro's rotation, a
// camera walking past a plane, rolling shutter, noise, 8-bit frames): PSNR gain per frame over
// the blurred frame and frames per second, for the default video job and, in the same run, the
// rotation-only baseline (what `photo` frame by frame would do). Flags vary the clip and the
// restoration; docs/video.md and docs/benchmarks.md have the commands and the numbers.
//
//   build/bench/video_bench [--frames N] [--texture kodimNN] [--gyro-start S] [--speed M_S]
//       [--depth M] [--exposure S] [--noise SIGMA] [--method hl|gauss|wiener] [--iterations N]
//       [--tile-px N] [--luma-chroma] [--reflect-border] [--cg N] [--no-guard] [--save DIR]
//       [--write-clip DIR]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "unshake/image/color.h"
#include "unshake/image/image_io.h"
#include "unshake/image/metrics.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sim/video_sim.h"
#include "unshake/video/video_pipeline.h"

namespace unshake {
namespace {

struct Flags {
  int frames = 20;
  std::string texture = "kodim08";
  double gyro_start_s = 30, speed_m_s = 1.5, depth_m = 2.75, exposure_s = 0.02, noise = 0.003;
  std::string method = "hl";
  int iterations = -1, tile_px = 160, cg = -1;
  bool guard = true, luma_chroma = false, reflect_border = false;
  std::string save;
  std::string write_clip;  // writes frame%03d.png, times.csv, camera.json, gyro.csv here and stops
};

// The clip as a user gives it to `unshake video` (the judged form), with its truth.
void WriteClip(const std::string& dir, const std::vector<SimulatedFrame>& frames,
               const Camera& camera, const ImuLog& log, int64_t begin_ns, int64_t end_ns) {
  std::FILE* times = std::fopen((dir + "/times.csv").c_str(), "w");
  if (!times) throw std::runtime_error("cannot write " + dir + "/times.csv");
  std::fprintf(times, "frame,exposure_start_s,exposure_s\n");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "/frame%03zu.png", i);
    WriteImage(dir + name, frames[i].blurred);
    std::snprintf(name, sizeof name, "/sharp%03zu.png", i);
    WriteImage(dir + name, frames[i].sharp);
    std::fprintf(times, "%zu,%.9f,%.9f\n", i, frames[i].exposure.start_ns * 1e-9,
                 frames[i].exposure.duration_ns * 1e-9);
  }
  std::fclose(times);
  std::FILE* cam = std::fopen((dir + "/camera.json").c_str(), "w");
  if (!cam) throw std::runtime_error("cannot write " + dir + "/camera.json");
  std::fprintf(cam, "{\"width\": %d, \"height\": %d, \"fx\": %.3f, \"readout_s\": %.6f}\n",
               camera.width, camera.height, camera.fx, camera.readout_ns * 1e-9);
  std::fclose(cam);
  std::FILE* gyro = std::fopen((dir + "/gyro.csv").c_str(), "w");
  if (!gyro) throw std::runtime_error("cannot write " + dir + "/gyro.csv");
  std::fprintf(gyro, "t,gx,gy,gz\n");
  const SensorSeries& g = log.gyro_rad_s();
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.t_ns[i] < begin_ns || g.t_ns[i] > end_ns) continue;
    std::fprintf(gyro, "%.9f,%.9g,%.9g,%.9g\n", g.t_ns[i] * 1e-9, g.values[i].x(), g.values[i].y(),
                 g.values[i].z());
  }
  std::fclose(gyro);
}

Flags Parse(int argc, char** argv) {
  Flags f;
  for (int i = 1; i < argc; ++i) {
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    const std::string a = argv[i];
    if (a == "--frames")
      f.frames = std::stoi(next());
    else if (a == "--texture")
      f.texture = next();
    else if (a == "--gyro-start")
      f.gyro_start_s = std::stod(next());
    else if (a == "--speed")
      f.speed_m_s = std::stod(next());
    else if (a == "--depth")
      f.depth_m = std::stod(next());
    else if (a == "--exposure")
      f.exposure_s = std::stod(next());
    else if (a == "--noise")
      f.noise = std::stod(next());
    else if (a == "--method")
      f.method = next();
    else if (a == "--iterations")
      f.iterations = std::stoi(next());
    else if (a == "--tile-px")
      f.tile_px = std::stoi(next());
    else if (a == "--no-guard")
      f.guard = false;
    else if (a == "--luma-chroma")
      f.luma_chroma = true;
    else if (a == "--reflect-border")
      f.reflect_border = true;
    else if (a == "--cg")
      f.cg = std::stoi(next());
    else if (a == "--save")
      f.save = next();
    else if (a == "--write-clip")
      f.write_clip = next();

    else {
      std::fprintf(stderr, "unknown flag %s\n", a.c_str());
      std::exit(2);
    }
  }
  return f;
}

struct Run {
  double mean_gain = 0, min_gain = 1e9, fps = 0;
};

Run Measure(const char* name, const std::vector<SimulatedFrame>& clip,
            const std::vector<FrameTime>& times, const ImuLog& log, const VideoOptions& options,
            const std::string& save) {
  std::vector<cv::Mat> blurred;
  for (const auto& f : clip) blurred.push_back(f.blurred);
  auto source = MemoryFrameSource(blurred);
  MemoryFrameSink sink;
  const VideoResult result = DeblurVideo(*source, TimingFromTable(times), log, options, sink);

  Run run;
  for (std::size_t i = 0; i < clip.size(); ++i) {
    // On the stored (sRGB) code values, as `unshake eval` and image-quality tools measure.
    const cv::Mat sharp = LinearToSrgb(QuantizeLikeFile(clip[i].sharp));
    const double before = Psnr(sharp, LinearToSrgb(QuantizeLikeFile(clip[i].blurred)));
    const double after = Psnr(sharp, LinearToSrgb(sink.frames[i]));
    const auto& r = result.report["frames"][i];
    std::printf(
        "%s frame %2zu blur %5.1f px shift %5.2f px  %6.2f -> %6.2f dB (%+.2f)  %s\n", name, i,
        r["blur_px"].get<double>(),
        r.contains("translation") ? r["translation"]["max_exposure_shift_px"].get<double>() : 0.0,
        before, after, after - before, r["guard"]["decision"].get<std::string>().c_str());
    run.mean_gain += (after - before) / clip.size();
    run.min_gain = std::min(run.min_gain, after - before);
    if (!save.empty() && i == clip.size() / 2) {
      WriteImage(save + "/" + name + "_sharp.png", clip[i].sharp);
      WriteImage(save + "/" + name + "_blurred.png", clip[i].blurred);
      WriteImage(save + "/" + name + "_out.png", sink.frames[i]);
    }
  }
  run.fps = result.frames / result.seconds;
  return run;
}

int Main(int argc, char** argv) {
  const Flags f = Parse(argc, argv);
  const std::string data =
      std::getenv("UNSHAKE_DATA") ? std::getenv("UNSHAKE_DATA") : UNSHAKE_DATA_DIR;
  const ImuLog log = ReadImuLog(data + "/phone_gyro/gyro_train.txt");
  const cv::Mat texture = ReadImage(data + "/kodak24/" + f.texture + ".png");
  Camera camera;
  camera.width = 640, camera.height = 360, camera.fx = camera.fy = 500;
  camera.cx = 319.5, camera.cy = 179.5;
  camera.readout_ns = SecondsToNs(0.02);
  WalkingClipOptions clip;
  clip.frames = f.frames;
  clip.exposure_s = f.exposure_s;
  clip.first_exposure_start_s = log.gyro_rad_s().t_ns.front() * 1e-9 + f.gyro_start_s;
  clip.velocity_m_s = Eigen::Vector3d(f.speed_m_s, 0, 0);
  clip.plane_depth_m = f.depth_m;
  clip.noise_sigma = f.noise;
  const CameraMotion rotation = CameraMotion::FromGyro(
      log, SecondsToNs(clip.first_exposure_start_s) - 100000000,
      SecondsToNs(clip.first_exposure_start_s + (f.frames + 1) / clip.frame_rate_hz), {});
  const std::vector<SimulatedFrame> frames = SimulateWalkingClip(texture, rotation, camera, clip);
  if (!f.write_clip.empty()) {
    WriteClip(
        f.write_clip, frames, camera, log, SecondsToNs(clip.first_exposure_start_s) - 500000000,
        SecondsToNs(clip.first_exposure_start_s + (f.frames + 1) / clip.frame_rate_hz) + 500000000);
    std::printf("wrote %d frames to %s\n", f.frames, f.write_clip.c_str());
    return 0;
  }
  std::vector<FrameTime> times;
  for (const auto& fr : frames)
    times.push_back({fr.exposure.start_ns, fr.exposure.duration_ns, fr.exposure.readout_ns});
  VideoOptions options;
  options.camera = camera;
  options.deconv.method = ParseDeconvMethod(f.method);
  if (f.iterations >= 0) options.deconv.iterations = f.iterations;
  options.tile_px = f.tile_px;
  if (f.luma_chroma) options.deconv.colour = DeconvColour::kLumaChroma;
  if (f.reflect_border) options.deconv.unknown_boundary = false;
  if (f.cg >= 0) options.deconv.cg_iterations = f.cg;
  options.guard.enabled = f.guard;
  VideoOptions rotation_only = options;
  rotation_only.translation_from_flow = false;
  const Run base = Measure("rotation-only", frames, times, log, rotation_only, f.save);
  const Run full = Measure("video", frames, times, log, options, f.save);
  std::printf("rotation-only: mean %+.2f dB, worst %+.2f dB, %.1f frames/s\n", base.mean_gain,
              base.min_gain, base.fps);
  std::printf(
      "video:         mean %+.2f dB, worst %+.2f dB, %.1f frames/s (%.2fx the baseline's speed)\n",
      full.mean_gain, full.min_gain, full.fps, full.fps / base.fps);
  return 0;
}

}  // namespace
}  // namespace unshake

int main(int argc, char** argv) { return unshake::Main(argc, argv); }
