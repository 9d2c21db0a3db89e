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

}  // namespace unshake::testing
