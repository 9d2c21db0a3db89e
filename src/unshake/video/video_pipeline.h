// The video job: per frame, the gyro's rotation (rolling shutter, the frame's own t_ref) plus the
// translation optical flow shows between neighbouring frames → kernel field → restoration →
// guard, streamed through a window of three frames so that memory does not grow with the clip.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "unshake/guard/guard.h"
#include "unshake/restore/deconvolve.h"
#include "unshake/sensor/camera.h"
#include "unshake/sensor/frame_times.h"
#include "unshake/sensor/imu_log.h"
#include "unshake/util/progress.h"
#include "unshake/video/flow_translation.h"
#include "unshake/video/frame_io.h"

namespace unshake {

struct VideoOptions {
  Camera camera;  // of the frames' size
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  // Where the translation comes from: the flow (GyroDVD's model) or nothing (rotation only).
  bool translation_from_flow = true;
  FlowTranslationOptions flow;
  int tile_px = 160;  // kernel and translation tiles (finer where the rotation needs it)
  DeconvOptions deconv = FastVideoDeconv();
  GuardOptions guard = VideoGuard();
  // Frames [first_frame, last_frame] are restored (last < 0: to the end); the others pass
  // through untouched.
  int first_frame = 0, last_frame = -1;
  ProgressCallback progress;

  // Whether frame `index` is in [first_frame, last_frame].
  bool Restores(int index) const {
    return index >= first_frame && (last_frame < 0 || index <= last_frame);
  }

  // The restoration the video job uses by default: measured in docs/video.md.
  static DeconvOptions FastVideoDeconv();
  // The guard for video: the skip rule and the ghost check after restoring (docs/guard.md).
  static GuardOptions VideoGuard();
};

struct VideoResult {
  int frames = 0, restored = 0, skipped = 0;
  int partial = 0;  // of the restored, those where some regions kept the input (the guard's rule 3)
  double seconds = 0;
  nlohmann::json report;  // {"frames": [...per frame...], "summary": {...}}
};

// A frame's exposure on the camera clock (from a frame-times file, or the container's time).
using FrameTiming = std::function<FrameTime(const VideoFrame&)>;
// The timing of a frame-times file: frame i is times[i] (std::invalid_argument past its end).
FrameTiming TimingFromTable(std::vector<FrameTime> times);

// Deblurs every frame of `source` into `sink` (not committed: the caller commits once all its
// outputs are written). `log` must cover every exposure. Throws std::invalid_argument for
// inconsistent inputs.
VideoResult DeblurVideo(FrameSource& source, const FrameTiming& timing, const ImuLog& log,
                        const VideoOptions& options, FrameSink& sink);

}  // namespace unshake
