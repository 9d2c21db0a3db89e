// The demo's photo, GoPro log and camera (demo/), found from this file's place in the tree so
// that the tests need no environment.
#pragma once

#include <filesystem>
#include <string>

namespace unshake::e2e {

inline std::filesystem::path DemoDir() {
  return std::filesystem::path(__FILE__).parent_path().parent_path() / "demo";
}

// The motion flags of demo/run.sh.
inline std::string DemoMotion() {
  const std::string d = DemoDir().string();
  return "--imu " + d + "/hero6.raw --camera " + d +
         "/camera.json --exposure-start 0.2 --exposure 0.1";
}

}  // namespace unshake::e2e
