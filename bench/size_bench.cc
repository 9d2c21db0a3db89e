// The photo pipeline's restoration at every size (issue 15): quality and time of the old
// defaults against the current ones, in the same run.
//
//   build/bench/size_bench [--sizes 0.25,2,6,12] [--configs old,hl,new] [--repeats 3]
//                          [--small-cases 5] [--small-set phone|heldout] [--blur-px 59] [--at 83]
//                          [--cache DIR]
//                          [--fx 0.9 | --exposure-ms 60] [--dump DIR] [--check-model 1]
//                          [--check-log 1]
//
// 0.25 MP: the five phone-gyro cases of PhotoGyro.PhoneGyroWindowsGain (tests/photo_gyro_test.cc:
// 500² kodak photos and coffee, 60 ms windows, fx = 0.9 W, 20 ms readout, σ = 0.2%). Larger
// sizes: a 3:4 mosaic of real photos (kodak24 and bsd68, each resized to a 500 px cell) blurred
// through DESIGN.md's physics (sim/simulate.h) by the phone_gyro window at --at seconds, fx =
// 0.9 W, 20 ms readout (rolling shutter), the exposure scaled so the longest kernel is about
// --blur-px, σ = 0.2%, 8-bit. The blurred mosaics are cached as PNGs in --cache.
//
// Configurations (Configure below): `new` today's defaults, `before` the defaults before the
// 48 px restoration tiles, `hl` with --method hl, each with +modifiers; the defaults before hl
// at every size and the tiles' model-error allowance: `new+method=gauss+modelerr=0`. Each run
// prints PSNR (linear, as the tests; and on 8-bit sRGB code values, as `unshake eval`), the
// best wall time of --repeats runs, the process CPU over wall, and the report's seconds per
// stage of the best run.
#include <malloc.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "unshake/guard/log_consistency.h"
#include "unshake/image/image_io.h"
#include "unshake/image/mat_allocator.h"
#include "unshake/image/metrics.h"
#include "unshake/motion/camera_motion.h"
#include "unshake/pipeline/photo_pipeline.h"
#include "unshake/restore/eff_operator.h"
#include "unshake/restore/eff_solve.h"
#include "unshake/sensor/imu_readers.h"
#include "unshake/sim/simulate.h"

namespace unshake {
namespace {

struct Flags {
  std::vector<double> sizes_mp = {0.25, 2, 6, 12};
  std::vector<std::string> configs = {"before", "new"};
  int repeats = 3;
  int small_cases = 5;              // how many of the 0.25 MP cases
  std::string small_set = "phone";  // phone (PhotoGyro's five) or heldout
  double blur_px = 59, at_s = 83;
  double fx_scale = 0.9;   // fx over the width of the large cases
  double exposure_ms = 0;  // > 0: this exposure, and fx solved for --blur-px instead
  std::string cache = "/tmp/unshake_size_bench";
  bool check_model = false;
  bool check_log = false;  // the guard's log check with other working sizes and patch counts
  std::string dump;  // where to write each run's sharp, blurred and restored PNGs ("": nowhere)
};

std::vector<std::string> SplitCommas(const std::string& v) {
  std::vector<std::string> out;
  std::stringstream s(v);
  for (std::string p; std::getline(s, p, ',');) out.push_back(p);
  return out;
}

Flags Parse(int argc, char** argv) {
  Flags f;
  for (int i = 1; i < argc; i += 2) {
    const std::string a = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "size_bench: %s needs a value\n", a.c_str());
      std::exit(2);
    }
    const std::string v = argv[i + 1];
    if (a == "--sizes") {
      f.sizes_mp.clear();
      for (const auto& s : SplitCommas(v)) f.sizes_mp.push_back(std::stod(s));
    } else if (a == "--configs") {
      f.configs = SplitCommas(v);
    } else if (a == "--repeats") {
      f.repeats = std::stoi(v);
    } else if (a == "--small-set") {
      f.small_set = v;
    } else if (a == "--small-cases") {
      f.small_cases = std::stoi(v);
    } else if (a == "--blur-px") {
      f.blur_px = std::stod(v);
    } else if (a == "--exposure-ms") {
      f.exposure_ms = std::stod(v);
    } else if (a == "--fx") {
      f.fx_scale = std::stod(v);
    } else if (a == "--at") {
      f.at_s = std::stod(v);
    } else if (a == "--check-model") {
      f.check_model = v == "1";
    } else if (a == "--check-log") {
      f.check_log = v == "1";
    } else if (a == "--dump") {
      f.dump = v;
    } else if (a == "--cache") {
      f.cache = v;
    } else {
      std::fprintf(stderr, "size_bench: unknown flag %s\n", a.c_str());
      std::exit(2);
    }
  }
  return f;
}

struct Case {
  const ImuLog* log = nullptr;
  std::string name;
  cv::Mat sharp, blurred;  // linear
  PhotoOptions options;
};

Camera CentredCamera(int w, int h, double fx, double readout_s) {
  Camera c;
  c.width = w, c.height = h, c.fx = c.fy = fx;
  c.cx = (w - 1) / 2.0, c.cy = (h - 1) / 2.0;
  c.readout_ns = SecondsToNs(readout_s);
  return c;
}

Case MakeCase(const std::string& name, const cv::Mat& sharp, const ImuLog& log, double at_s,
              double exposure_s, double noise, uint64_t seed, double fx_scale = 0.9) {
  Case c;
  c.log = &log;
  c.name = name;
  c.sharp = sharp;
  c.options.camera = CentredCamera(sharp.cols, sharp.rows, fx_scale * sharp.cols, 0.02);
  c.options.exposure.start_ns = log.begin_ns() + SecondsToNs(at_s);
  c.options.exposure.duration_ns = SecondsToNs(exposure_s);
  c.options.exposure.readout_ns = c.options.camera.readout_ns;
  const Exposure& e = c.options.exposure;
  const CameraMotion motion = CameraMotion::FromGyro(log, e.start_ns, e.end_ns(), {});
  SimulateOptions so;
  so.noise_sigma = noise;
  so.seed = seed;
  c.blurred = QuantizeLikeFile(SimulateBlur(sharp, motion, c.options.camera, e, so));
  return c;
}

// Photos and gyro windows the defaults were not tuned on (0.13-0.27 MP, other moments).
std::vector<Case> HeldOutCases(const std::string& data, const ImuLog& log, int count) {
  const std::vector<std::pair<std::string, double>> photos = {
      {"demo_images/astronaut.png", 30.0}, {"demo_images/chelsea.png", 66.0},
      {"demo_images/rocket.jpg", 101.0},   {"kodak24/kodim09.png", 140.0},
      {"kodak24/kodim12.png", 170.0},      {"kodak24/kodim02.png", 5.0}};
  std::vector<Case> cases;
  for (std::size_t n = 0; n < photos.size() && static_cast<int>(n) < count; ++n) {
    const cv::Mat sharp = ReadImage(data + "/" + photos[n].first);
    cases.push_back(MakeCase(photos[n].first, sharp, log, photos[n].second, 0.06, 0.002, 10 + n));
  }
  return cases;
}

// The five PhotoGyro phone cases, exactly as the test makes them.
std::vector<Case> SmallCases(const std::string& data, const ImuLog& log, int count,
                             const std::string& set) {
  const std::vector<std::pair<std::string, double>> photos = {{"kodak24/kodim01.png", 12.0},
                                                              {"kodak24/kodim03.png", 47.0},
                                                              {"kodak24/kodim05.png", 83.0},
                                                              {"kodak24/kodim07.png", 121.0},
                                                              {"demo_images/coffee.png", 150.0}};
  std::vector<Case> cases;
  if (set == "heldout") return HeldOutCases(data, log, count);
  for (std::size_t n = 0; n < photos.size() && static_cast<int>(n) < count; ++n) {
    const cv::Mat sharp = ReadImage(data + "/" + photos[n].first);
    cases.push_back(MakeCase(photos[n].first, sharp, log, photos[n].second, 0.06, 0.002, n));
  }
  return cases;
}

// A mosaic of real photos, 4:3, about `mp` megapixels, 500 px cells.
cv::Mat Mosaic(const std::string& data, double mp) {
  std::vector<std::string> files;
  for (int k = 1; k <= 12; ++k)
    files.push_back(cv::format("%s/kodak24/kodim%02d.png", data.c_str(), k));
  for (const auto& e : std::filesystem::directory_iterator(data + "/bsd68")) {
    if (e.path().extension() == ".png") files.push_back(e.path());
  }
  std::sort(files.begin() + 12, files.end());
  const int w = static_cast<int>(std::lround(std::sqrt(mp * 1e6 * 4 / 3) / 4) * 4);
  const int h = w * 3 / 4;
  cv::Mat out(h, w, CV_32FC3);
  constexpr int kCell = 500;
  int i = 0;
  for (int y = 0; y < h; y += kCell) {
    for (int x = 0; x < w; x += kCell, ++i) {
      cv::Mat photo = ReadImage(files[i % files.size()]), cell;
      if (photo.channels() == 1) cv::cvtColor(photo, photo, cv::COLOR_GRAY2BGR);
      cv::resize(photo, cell, cv::Size(kCell, kCell), 0, 0, cv::INTER_AREA);
      const cv::Rect r = cv::Rect(x, y, kCell, kCell) & cv::Rect(0, 0, w, h);
      cell(cv::Rect(0, 0, r.width, r.height)).copyTo(out(r));
    }
  }
  return out;
}

// The exposure whose longest kernel is about `blur_px` (extents grow about linearly).
double ExposureForBlur(const ImuLog& log, const Camera& camera, double at_s, double blur_px) {
  double exposure_s = 0.02;
  for (int pass = 0; pass < 3; ++pass) {
    PhotoOptions o;
    o.camera = camera;
    o.exposure.start_ns = log.begin_ns() + SecondsToNs(at_s);
    o.exposure.duration_ns = SecondsToNs(exposure_s);
    o.exposure.readout_ns = camera.readout_ns;
    const double extent =
        DescribeKernelField(PhotoKernelField(log, o))["max_extent_px"].get<double>();
    exposure_s *= blur_px / std::max(extent, 1.0);
  }
  return exposure_s;
}

// The fx over the width whose longest kernel is about `blur_px` with this exposure.
double FxForBlur(const ImuLog& log, int w, int h, double at_s, double exposure_s, double blur_px) {
  double fx_scale = 0.9;
  for (int pass = 0; pass < 3; ++pass) {
    PhotoOptions o;
    o.camera = CentredCamera(w, h, fx_scale * w, 0.02);
    o.exposure.start_ns = log.begin_ns() + SecondsToNs(at_s);
    o.exposure.duration_ns = SecondsToNs(exposure_s);
    o.exposure.readout_ns = o.camera.readout_ns;
    const double extent =
        DescribeKernelField(PhotoKernelField(log, o))["max_extent_px"].get<double>();
    fx_scale *= blur_px / std::max(extent, 1.0);
  }
  return fx_scale;
}

Case LargeCase(const std::string& data, const ImuLog& log, double mp, Flags f) {
  const cv::Mat sharp = Mosaic(data, mp);
  if (f.exposure_ms > 0) {
    f.fx_scale = FxForBlur(log, sharp.cols, sharp.rows, f.at_s, f.exposure_ms * 1e-3, f.blur_px);
  }
  const Camera camera = CentredCamera(sharp.cols, sharp.rows, f.fx_scale * sharp.cols, 0.02);
  const double exposure_s =
      f.exposure_ms > 0 ? f.exposure_ms * 1e-3 : ExposureForBlur(log, camera, f.at_s, f.blur_px);
  const std::string name = cv::format("mosaic %dx%d @%gs %.1fms fx %.2fW", sharp.cols, sharp.rows,
                                      f.at_s, exposure_s * 1e3, f.fx_scale);
  std::filesystem::create_directories(f.cache);
  const std::string path =
      cv::format("%s/mosaic_%dx%d_at%g_%gpx_fx%.3f_%gms.png", f.cache.c_str(), sharp.cols,
                 sharp.rows, f.at_s, f.blur_px, f.fx_scale, exposure_s * 1e3);
  Case c;
  if (std::filesystem::exists(path)) {
    c.log = &log;
    c.name = name;
    c.sharp = sharp;
    c.options.camera = camera;
    c.options.exposure.start_ns = log.begin_ns() + SecondsToNs(f.at_s);
    c.options.exposure.duration_ns = SecondsToNs(exposure_s);
    c.options.exposure.readout_ns = camera.readout_ns;
    c.blurred = ReadImage(path);  // the 8-bit file holds exactly the quantized values
  } else {
    c = MakeCase(name, sharp, log, f.at_s, exposure_s, 0.002, 7, f.fx_scale);
    WriteImage(path, c.blurred);
  }
  return c;
}

// PSNR of the noise-free simulation against the pipeline's kernel field applied to the sharp
// photo (the EFF model): how well the restoration's model explains the case.
// Half the L1 distance between neighbouring restoration tiles' kernels (centred, padded to a
// common size): 0 where the field is uniform, 1 where neighbours share no mass.
std::pair<double, double> NeighbourKernelDistance(const KernelField& field) {
  auto distance = [](const cv::Mat& a, const cv::Mat& b) {
    const int w = std::max(a.cols, b.cols), h = std::max(a.rows, b.rows);
    auto pad = [&](const cv::Mat& k) {
      cv::Mat out;
      cv::copyMakeBorder(k, out, (h - k.rows) / 2, h - k.rows - (h - k.rows) / 2, (w - k.cols) / 2,
                         w - k.cols - (w - k.cols) / 2, cv::BORDER_CONSTANT, 0);
      return out;
    };
    return 0.5 * cv::norm(pad(a), pad(b), cv::NORM_L1);
  };
  double sum = 0, worst = 0;
  int n = 0;
  for (int ty = 0; ty < field.tiles_y(); ++ty) {
    for (int tx = 0; tx < field.tiles_x(); ++tx) {
      for (const auto& [nx, ny] : {std::pair{tx + 1, ty}, std::pair{tx, ty + 1}}) {
        if (nx >= field.tiles_x() || ny >= field.tiles_y()) continue;
        const double d = distance(field.kernel(tx, ty), field.kernel(nx, ny));
        sum += d;
        worst = std::max(worst, d);
        ++n;
      }
    }
  }
  return {n ? sum / n : 0, worst};
}

double ModelPsnr(const Case& c, const ImuLog& log, const KernelField& field) {
  const cv::Size pad(field.MaxRadiusX(), field.MaxRadiusY());
  const EffOperator op(field, pad);
  const Exposure& e = c.options.exposure;
  const cv::Mat clean = SimulateBlur(
      c.sharp, CameraMotion::FromGyro(log, e.start_ns, e.end_ns(), {}), c.options.camera, e, {});
  std::vector<cv::Mat> channels, blurred;
  cv::split(c.sharp, channels);
  for (cv::Mat& ch : channels) {
    cv::Mat padded;
    cv::copyMakeBorder(ch, padded, pad.height, pad.height, pad.width, pad.width,
                       cv::BORDER_REPLICATE);
    blurred.push_back(op.Apply(padded));
  }
  cv::Mat model;
  cv::merge(blurred, model);
  const int m = std::max(pad.width, pad.height);
  return Psnr(clean, model, m);
}

// A base configuration, then its modifiers "+key=value": method (auto, hl, gauss, ...), model
// (auto, tiles, eff), tile (the restoration tile, px),
// cg (masked CG iterations), eff (EFF CG iterations per step), effsteps (EFF hl steps), polish,
// iterations (hl steps of the tiles), refill (-1, 0, 1), noise (the σ given, linear), modelerr
// (DeconvOptions::model_error_sigma), rblurs and rfrac (the large photos' restoration grid: its
// cap in blur lengths and its trajectory tolerance as a fraction of the blur). Bases: `new`
// (today's defaults), `before` (the defaults before the 48 px restoration tiles: at least 32 px, 3
// CG iterations per EFF step), `hl` (`new` with --method hl).
PhotoOptions Configure(const std::string& config, const Case& c) {
  PhotoOptions o = c.options;
  const double mp = c.blurred.total() / 1e6;
  std::vector<std::string> parts;
  std::stringstream s(config);
  for (std::string p; std::getline(s, p, '+');) parts.push_back(p);
  const std::string base = parts.empty() ? "" : parts[0];
  if (base == "before") {
    const KernelField field = PhotoKernelField(*c.log, o);
    const int size = 2 * std::max(field.MaxRadiusX(), field.MaxRadiusY()) + 1;
    o.restore_tile_px = std::max({32, size / 2, static_cast<int>(std::sqrt(mp * 1e6 / 400.0))});
    o.deconv.eff_iterations = 3;
  } else if (base == "hl") {
    o.deconv.method = DeconvMethod::kHl;
  } else if (base != "new") {
    std::fprintf(stderr, "size_bench: unknown config %s (new, before, hl)\n", config.c_str());
    std::exit(2);
  }
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const auto eq = parts[i].find('=');
    const std::string key = parts[i].substr(0, eq), value = parts[i].substr(eq + 1);
    if (key == "method") {
      o.deconv.method = ParseDeconvMethod(value);
    } else if (key == "model") {
      o.deconv.forward_model = ParseForwardModel(value);
    } else if (key == "tile") {
      o.restore_tile_px = std::stoi(value);
    } else if (key == "rblurs") {
      o.restore_tile_blurs = std::stod(value);
    } else if (key == "rfrac") {
      o.restore_difference_fraction = std::stod(value);
    } else if (key == "modelerr") {
      o.deconv.model_error_sigma = std::stod(value);
    } else if (key == "noise") {
      o.deconv.noise_sigma = std::stod(value);
    } else if (key == "effsteps") {
      o.deconv.eff_steps = std::stoi(value);
    } else if (key == "cg") {
      o.deconv.cg_iterations = std::stoi(value);
    } else if (key == "eff") {
      o.deconv.eff_iterations = std::stoi(value);
    } else if (key == "refill") {
      o.deconv.hl_refill = std::stoi(value);
    } else if (key == "polish") {
      o.deconv.hl_polish = std::stoi(value);
    } else if (key == "iterations") {
      o.deconv.iterations = std::stoi(value);
    } else {
      std::fprintf(stderr, "size_bench: unknown modifier %s\n", parts[i].c_str());
      std::exit(2);
    }
  }
  return o;
}

double CpuSeconds() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double SrgbPsnr(const cv::Mat& sharp, const cv::Mat& image) {
  cv::Mat a, b;
  EncodeForWriting(sharp, {}).convertTo(a, CV_32F, 1 / 255.0);
  EncodeForWriting(image, {}).convertTo(b, CV_32F, 1 / 255.0);
  return Psnr(a, b);
}

struct Run {
  double psnr = 0, srgb = 0, blurred = 0, blurred_srgb = 0, wall = 1e9, cpu = 0;
  std::string method, stages;
};

Run Measure(const Case& c, const PhotoOptions& o, const ImuLog& log, int repeats,
            const std::string& dump) {
  Run best;
  for (int r = 0; r < repeats; ++r) {
    const double cpu0 = CpuSeconds();
    const auto t0 = std::chrono::steady_clock::now();
    const PhotoResult result = DeblurPhoto(c.blurred, log, o);
    if (!result.restored && r == 0) {
      std::printf("%s: not restored: %s\n", c.name.c_str(), result.report["guard"].dump().c_str());
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = CpuSeconds() - cpu0;
    if (wall < best.wall) {
      best.wall = wall;
      best.cpu = cpu;
      best.method = result.report["method"].get<std::string>() + "/" +
                    ForwardModelName(result.deconv.forward_model);
      std::ostringstream s;
      s << cv::format(
          "sigma %.4f tile %d ", result.deconv.noise_sigma,
          result.field.width() / std::max(1, result.report["restore_grid"][0].get<int>()));
      for (const auto& [stage, sec] : result.report["seconds"].items()) {
        s << stage << " " << cv::format("%.2f", sec.get<double>()) << " ";
      }
      best.stages = s.str();
    }
    if (!dump.empty() && r == 0) {
      std::filesystem::create_directories(std::filesystem::path(dump).parent_path());
      WriteImage(dump + "_restored.png", result.latent);
      WriteImage(dump + "_blurred.png", c.blurred);
      WriteImage(dump + "_sharp.png", c.sharp);
    }
    best.psnr = Psnr(c.sharp, result.latent);
    best.srgb = SrgbPsnr(c.sharp, result.latent);
  }
  best.blurred = Psnr(c.sharp, c.blurred);
  best.blurred_srgb = SrgbPsnr(c.sharp, c.blurred);
  return best;
}

int Main(int argc, char** argv) {
  const Flags f = Parse(argc, argv);
  const std::string data =
      std::getenv("UNSHAKE_DATA") ? std::getenv("UNSHAKE_DATA") : UNSHAKE_DATA_DIR;
  const ImuLog log = ReadImuLog(data + "/phone_gyro/gyro_train.txt");
  std::printf("%-6s %-44s %-7s %-9s %14s %14s %7s %6s %5s  %s\n", "MP", "case", "config", "ran",
              "lin blur→out", "sRGB blur→out", "wall s", "cpu s", "cpu/w", "stages (best run)");
  for (double mp : f.sizes_mp) {
    const std::vector<Case> cases = mp <= 0.3 ? SmallCases(data, log, f.small_cases, f.small_set)
                                              : std::vector<Case>{LargeCase(data, log, mp, f)};
    if (f.check_model) {
      for (const Case& c : cases) {
        const KernelField field = PhotoKernelField(log, c.options);
        const KernelField restore =
            PhotoRestorationField(PhotoMotion(log, c.options), field, c.options);
        std::printf("%-6.2f %-44s model PSNR %.2f dB, on the restore grid %.2f dB\n", mp,
                    c.name.c_str(), ModelPsnr(c, log, field), ModelPsnr(c, log, restore));
        const auto [mean, worst] = NeighbourKernelDistance(restore);
        std::printf(
            "%-6.2f %-44s restore grid %dx%d, neighbour kernel distance mean %.3f max %.3f\n", mp,
            c.name.c_str(), restore.tiles_x(), restore.tiles_y(), mean, worst);
      }
    }
    if (f.check_log) {
      for (const Case& c : cases) {
        for (const auto& [side, patches] :
             {std::pair{1024, 8}, {1024, 16}, {1536, 8}, {2048, 8}, {2048, 16}}) {
          LogConsistencyOptions lo;
          lo.objective.max_long_side_px = side;
          lo.objective.patches = patches;
          const LogConsistency r = CheckLogConsistency(
              c.blurred, log, c.options.camera, c.options.exposure, c.options.gyro_bias_rad_s, lo);
          std::printf(
              "%-6.2f %-44s log check %4d px %2d patches: %s given %.3f best other %.3f "
              "at %+.0f ms, median %.3f\n",
              mp, c.name.c_str(), side, patches, r.consistent ? "consistent" : "REFUSED",
              r.cost_at_given, r.best_far_cost, r.best_shift_ms, r.median_cost);
          std::fflush(stdout);
        }
      }
    }
    for (const std::string& config : f.configs) {
      double sum_psnr = 0, sum_srgb = 0, sum_wall = 0, sum_cpu = 0;
      for (const Case& c : cases) {
        std::string dump;
        if (!f.dump.empty()) {
          dump = cv::format("%s/%.2fmp_%s_%s", f.dump.c_str(), mp,
                            std::filesystem::path(c.name).stem().c_str(), config.c_str());
        }
        const Run r = Measure(c, Configure(config, c), log, f.repeats, dump);
        std::printf("%-6.2f %-44s %-7s %-9s %6.2f→%6.2f %6.2f→%6.2f %7.2f %6.2f %5.2f  %s\n",
                    c.blurred.total() / 1e6, c.name.c_str(), config.c_str(), r.method.c_str(),
                    r.blurred, r.psnr, r.blurred_srgb, r.srgb, r.wall, r.cpu, r.cpu / r.wall,
                    r.stages.c_str());
        std::fflush(stdout);
        sum_psnr += r.psnr, sum_srgb += r.srgb, sum_wall += r.wall, sum_cpu += r.cpu;
      }
      const double n = static_cast<double>(cases.size());
      std::printf("%-6.2f %-44s %-7s mean: linear %.2f dB, sRGB %.2f dB, wall %.2f s, cpu %.2f s\n",
                  mp, "", config.c_str(), sum_psnr / n, sum_srgb / n, sum_wall / n, sum_cpu / n);
    }
  }
  return 0;
}

}  // namespace
}  // namespace unshake

// As the CLI's main does (src/unshake/exe/main.cc): keep freed FFT windows for reuse, images on
// huge pages.
int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  unshake::UseHugePageMatAllocator();
  return unshake::Main(argc, argv);
}
