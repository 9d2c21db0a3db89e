// GoPro GPMF telemetry: the GYRO and ACCL streams of an .mp4's gpmd track, or of one raw
// payload (.raw/.bin: a file that starts with "DEVC"). The container is found from the bytes
// ("ftyp" at offset 4 is MP4), not from the extension.
//
// KLV: 4-char key, type byte, struct size, big-endian 16-bit repeat, data padded to 4 bytes;
// type 0 nests (DEVC > STRM). Per STRM the sticky SCAL (1 or 3 values), ORIN, ORIO, MTRX, STNM
// and STMP are read; GYRO and ACCL may be any numeric type with 3 axes per sample. The first DEVC
// carrying a stream wins (a BLE sensor's DEVC comes later). Physical value = raw / SCAL.
//
// MP4: moov > trak whose mdia/hdlr is 'meta' and whose stsd entry is 'gpmd'; payload offsets
// from stsz + stsc + stco/co64, payload times from stts in the mdhd timescale. Only the moov box
// and the payloads are read. Every length and entry count is checked against its container and
// the file size before anything is allocated (moov <= 256 MiB, payload <= 64 MiB); a truncated
// or oversize box is a ParseError naming the byte offset.
//
// Timing: the sample rate is estimated across payloads, by a least-squares line through
// (cumulative sample count, payload start time) over all payload starts; sample i is at
// t0 + i * dt. Per-payload spreading would make the spacing jump at every boundary, since
// payloads hold 392 or 399 samples but all "last" 1.001 s in stts (karma.mp4: 396.9 Hz; its last
// payload holds only 28 samples, so payload ends are not used). Times are on the MP4 clock
// (seconds from the start of the track). STMP is ignored in MP4s. A raw payload has no
// container: its samples are spread over 1.001 s from t = 0, or from the gyro stream's STMP (us)
// when it has one.
//
// Axes: values are returned in unshake's camera axes (x right, y down, z forward), so a GoPro
// log needs imu_to_camera = identity. GoPro labels its IMU axes X = right, Y = forward (out of
// the lens), Z = up (gpmf-parser README figure, and the stream name "Accelerometer (up/down,
// right/left, forward/back)" stored in Z,X,Y order); so camera = (X, -Z, Y). Which GoPro axis each
// stored channel is comes from, in this order:
//   1. ORIN, e.g. "YxZ": channel i is the axis of letter i, lowercase = negative (HERO6+BLE,
//      MAX "XzY");
//   2. MTRX with ORIO: ORIO names the axis of each row of MTRX x stored;
//   3. the channel list in STNM: "Gyroscope (z,x,y)" (HERO5, HERO6 v1.60, Fusion, Karma), or
//      the up/down, right/left, forward/back words;
//   4. HERO5's Z,X,Y.
// Checked on the samples: the accelerometer mean is (0, -9.8, 0)-ish, gravity's reaction pointing
// up = -y, for hero5.raw, karma.raw/mp4, hero6.raw (STNM), hero6+ble.raw (ORIN "YxZ") and
// max-heromode.mp4 (ORIN "XzY"); that pins Z = up. That X is right rather than left (and so Y
// forward rather than back) rests on GoPro's naming, not on a measurement.
#pragma once

#include <filesystem>

#include "unshake/sensor/imu_log.h"

namespace unshake {

ImuLog ReadGpmf(const std::filesystem::path& path);

}  // namespace unshake
