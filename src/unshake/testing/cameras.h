// Cameras the tests share.
#pragma once

#include "unshake/sensor/camera.h"

namespace unshake::testing {

// Square pixels, principal point at the image centre, identity IMU axes, no time offset.
inline Camera CentredCamera(int width, int height, double fx, double readout_s = 0) {
  Camera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = fx;
  c.cx = (width - 1) / 2.0;
  c.cy = (height - 1) / 2.0;
  c.readout_ns = SecondsToNs(readout_s);
  return c;
}

// The NVIDIA Shield tablet of deepgyro/raw_shield_tablet: calibration.txt's intrinsics and
// readout (its IMU axes and time offset are what the tests work out).
inline Camera ShieldTabletCamera() {
  Camera c;
  c.width = 1920;
  c.height = 1080;
  c.fx = c.fy = 1558.6899;
  c.cx = 939.6533;
  c.cy = 518.4131;
  c.readout_ns = 24494400;
  return c;
}

}  // namespace unshake::testing
