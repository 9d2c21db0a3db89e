#include "unshake/sensor/gpmf_reader.h"

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "unshake/util/errors.h"

namespace unshake {

namespace {

// Limits that keep a corrupt length field from turning into a huge allocation.
constexpr uint64_t kMaxMoovBytes = 256ull << 20;
constexpr uint64_t kMaxPayloadBytes = 64ull << 20;
constexpr uint32_t kMaxPayloads = 1u << 24;  // one a second: half a year of recording
constexpr int kMaxNesting = 8;
// A raw payload (no container) covers one GPMF second of a 29.97 fps clip.
constexpr double kRawPayloadDurationS = 1.001;

constexpr uint32_t FourCc(const char (&s)[5]) {
  return (uint32_t(uint8_t(s[0])) << 24) | (uint32_t(uint8_t(s[1])) << 16) |
         (uint32_t(uint8_t(s[2])) << 8) | uint32_t(uint8_t(s[3]));
}

std::string FourCcName(uint32_t key) {
  std::string s(4, '?');
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((key >> (24 - 8 * i)) & 0xff);
    s[i] = (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

// Big-endian reads from a byte buffer; every read is bounds-checked.
class Bytes {
 public:
  Bytes(const std::string& file, std::vector<uint8_t> data, uint64_t file_offset)
      : file_(file), data_(std::move(data)), file_offset_(file_offset) {}

  uint64_t size() const { return data_.size(); }
  const uint8_t* at(uint64_t pos, uint64_t n) const {
    if (pos > data_.size() || n > data_.size() - pos) {
      throw ParseError(file_, 0, "truncated data at byte " + std::to_string(file_offset_ + pos));
    }
    return data_.data() + pos;
  }
  uint8_t U8(uint64_t pos) const { return *at(pos, 1); }
  uint16_t U16(uint64_t pos) const {
    const uint8_t* p = at(pos, 2);
    return static_cast<uint16_t>((p[0] << 8) | p[1]);
  }
  uint32_t U32(uint64_t pos) const {
    const uint8_t* p = at(pos, 4);
    return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | p[3];
  }
  uint64_t U64(uint64_t pos) const { return (uint64_t(U32(pos)) << 32) | U32(pos + 4); }
  uint64_t file_offset(uint64_t pos) const { return file_offset_ + pos; }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::vector<uint8_t> data_;
  uint64_t file_offset_;
};

// ---------------------------------------------------------------------------------------------
// GPMF KLV

// One GYRO or ACCL block of one payload, already scaled and in camera axes.
struct SensorBlock {
  std::vector<Eigen::Vector3d> values;
  std::optional<double> stmp_s;  // STMP: time of the first sample, if the stream has one
};

struct PayloadData {
  std::optional<SensorBlock> gyro, accel;
};

int ElementSize(char type) {
  switch (type) {
    case 'b':
    case 'B':
    case 'c':
      return 1;
    case 's':
    case 'S':
      return 2;
    case 'l':
    case 'L':
    case 'f':
    case 'F':
    case 'q':
      return 4;
    case 'd':
    case 'j':
    case 'J':
    case 'Q':
      return 8;
    default:
      return 0;
  }
}

// Reads element `i` of a numeric KLV as a double.
double ReadNumber(const Bytes& b, uint64_t pos, char type) {
  switch (type) {
    case 'b':
      return static_cast<int8_t>(b.U8(pos));
    case 'B':
      return b.U8(pos);
    case 's':
      return static_cast<int16_t>(b.U16(pos));
    case 'S':
      return b.U16(pos);
    case 'l':
      return static_cast<int32_t>(b.U32(pos));
    case 'L':
      return b.U32(pos);
    case 'j':
      return static_cast<double>(static_cast<int64_t>(b.U64(pos)));
    case 'J':
      return static_cast<double>(b.U64(pos));
    case 'f': {
      const uint32_t u = b.U32(pos);
      float f;
      std::memcpy(&f, &u, 4);
      return f;
    }
    case 'd': {
      const uint64_t u = b.U64(pos);
      double d;
      std::memcpy(&d, &u, 8);
      return d;
    }
    case 'q':
      return static_cast<int32_t>(b.U32(pos)) / 65536.0;
    case 'Q':
      return static_cast<double>(static_cast<int64_t>(b.U64(pos))) / 4294967296.0;
    default:
      return std::nan("");
  }
}

struct Klv {
  uint32_t key;
  char type;
  uint32_t struct_size, repeat;
  uint64_t data;  // position of the payload in the buffer
  uint64_t size() const { return uint64_t(struct_size) * repeat; }
};

// The KLV entries of one nesting level [begin, end).
std::vector<Klv> ReadKlvs(const Bytes& b, uint64_t begin, uint64_t end) {
  std::vector<Klv> out;
  uint64_t pos = begin;
  while (pos + 8 <= end) {
    Klv k{b.U32(pos), static_cast<char>(b.U8(pos + 4)), b.U8(pos + 5), b.U16(pos + 6), pos + 8};
    if (k.key == 0) break;  // zero padding at the end of a payload
    const uint64_t padded = (k.size() + 3) & ~uint64_t(3);
    if (padded > end - k.data) {
      throw ParseError(b.file(), 0,
                       "GPMF key " + FourCcName(k.key) + " at byte " +
                           std::to_string(b.file_offset(pos)) + " claims " +
                           std::to_string(k.size()) + " bytes, more than its container holds");
    }
    out.push_back(k);
    pos = k.data + padded;
  }
  return out;
}

std::string ReadString(const Bytes& b, const Klv& k) {
  const uint8_t* p = b.at(k.data, k.size());
  std::string s(reinterpret_cast<const char*>(p), k.size());
  if (auto z = s.find('\0'); z != std::string::npos) s.resize(z);
  return s;
}

std::vector<double> ReadNumbers(const Bytes& b, const Klv& k) {
  const int es = ElementSize(k.type);
  if (es == 0 || k.type == 'c' || k.type == 'F') {
    throw ParseError(
        b.file(), 0,
        "GPMF key " + FourCcName(k.key) + " has non-numeric type '" + std::string(1, k.type) + "'");
  }
  const uint64_t n = k.size() / es;
  std::vector<double> v(n);
  for (uint64_t i = 0; i < n; ++i) v[i] = ReadNumber(b, k.data + i * es, k.type);
  return v;
}

// GoPro's IMU axis labels (gpmf-parser README, "IMU Orientation Uses These Axis Labels", and the
// stream name "Accelerometer (up/down, right/left, forward/back)" stored in Z,X,Y order):
// X = right, Y = forward (out of the lens), Z = up. unshake's camera axes are x right, y down,
// z forward, so cam = (X, -Z, Y).
const Eigen::Matrix3d& CamFromGoPro() {
  static const Eigen::Matrix3d m = [] {
    Eigen::Matrix3d r;
    r << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    return r;
  }();
  return m;
}

// An axis letter: 0/1/2 for X/Y/Z, sign -1 for lowercase or a leading '-'.
std::optional<std::pair<int, double>> AxisToken(std::string t) {
  auto trim = [](std::string s) {
    const auto a = s.find_first_not_of(" \t");
    if (a == std::string::npos) return std::string();
    return s.substr(a, s.find_last_not_of(" \t") - a + 1);
  };
  t = trim(t);
  double sign = 1;
  if (!t.empty() && (t[0] == '-' || t[0] == '+')) {
    sign = t[0] == '-' ? -1 : 1;
    t = trim(t.substr(1));
  }
  std::string l = t;
  for (char& c : l) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (l == "x") return std::make_pair(0, sign);
  if (l == "y") return std::make_pair(1, sign);
  if (l == "z") return std::make_pair(2, sign);
  // Word forms, positive direction first as GoPro writes them.
  if (l.rfind("right", 0) == 0) return std::make_pair(0, sign);
  if (l.rfind("left", 0) == 0) return std::make_pair(0, -sign);
  if (l.rfind("forward", 0) == 0 || l.rfind("front", 0) == 0) return std::make_pair(1, sign);
  if (l.rfind("back", 0) == 0) return std::make_pair(1, -sign);
  if (l.rfind("up", 0) == 0) return std::make_pair(2, sign);
  if (l.rfind("down", 0) == 0) return std::make_pair(2, -sign);
  return std::nullopt;
}

// GoPro axes from stored channels, from a 3-letter ORIN ("YxZ": channel i is the axis of letter
// i, lowercase negative).
std::optional<Eigen::Matrix3d> FromOrin(const std::string& orin) {
  if (orin.size() != 3) return std::nullopt;
  Eigen::Matrix3d g = Eigen::Matrix3d::Zero();
  std::array<bool, 3> used{};
  for (int i = 0; i < 3; ++i) {
    const char c = orin[i];
    const char u = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (u < 'X' || u > 'Z' || used[u - 'X']) return std::nullopt;
    used[u - 'X'] = true;
    g(u - 'X', i) = c == u ? 1.0 : -1.0;
  }
  return g;
}

// From a stream name such as "Gyroscope (z,x,y)" or "Accelerometer (up/down, right/left,
// forward/back)": the parenthesized list names the stored channels in order.
std::optional<Eigen::Matrix3d> FromStreamName(const std::string& name) {
  const auto open = name.find('('), close = name.find(')');
  if (open == std::string::npos || close == std::string::npos || close < open) return std::nullopt;
  const std::string list = name.substr(open + 1, close - open - 1);
  std::vector<std::string> tokens;
  std::size_t start = 0;
  while (true) {
    const auto comma = list.find(',', start);
    tokens.push_back(
        list.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (tokens.size() != 3) return std::nullopt;
  Eigen::Matrix3d g = Eigen::Matrix3d::Zero();
  std::array<bool, 3> used{};
  for (int i = 0; i < 3; ++i) {
    const auto a = AxisToken(tokens[i]);
    if (!a || used[a->first]) return std::nullopt;
    used[a->first] = true;
    g(a->first, i) = a->second;
  }
  return g;
}

// From MTRX (row-major, output = M x stored) and ORIO (the GoPro axis of each output row).
std::optional<Eigen::Matrix3d> FromMatrix(const std::vector<double>& mtrx,
                                          const std::string& orio) {
  const auto o = FromOrin(orio);
  if (!o || mtrx.size() != 9) return std::nullopt;
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = mtrx[3 * r + c];
  if (!m.allFinite()) return std::nullopt;
  return Eigen::Matrix3d(*o * m);
}

// One STRM: its sticky properties and, if it is GYRO or ACCL, its samples.
void ReadStream(const Bytes& b, const Klv& strm, PayloadData& out) {
  std::vector<double> scal;
  std::optional<std::string> orin, orio, stnm;
  std::vector<double> mtrx;
  std::optional<double> stmp_s;
  for (const Klv& k : ReadKlvs(b, strm.data, strm.data + strm.size())) {
    switch (k.key) {
      case FourCc("SCAL"):
        scal = ReadNumbers(b, k);
        break;
      case FourCc("ORIN"):
        orin = ReadString(b, k);
        break;
      case FourCc("ORIO"):
        orio = ReadString(b, k);
        break;
      case FourCc("STNM"):
        stnm = ReadString(b, k);
        break;
      case FourCc("MTRX"):
        mtrx = ReadNumbers(b, k);
        break;
      case FourCc("STMP"): {
        const auto v = ReadNumbers(b, k);
        if (!v.empty()) stmp_s = v[0] * 1e-6;  // microseconds
        break;
      }
      case FourCc("GYRO"):
      case FourCc("ACCL"): {
        const bool is_gyro = k.key == FourCc("GYRO");
        const std::string what = FourCcName(k.key);
        const int es = ElementSize(k.type);
        if (es == 0 || k.type == 'c' || k.type == 'F' || k.struct_size != 3u * es) {
          throw ParseError(b.file(), 0,
                           what + " at byte " + std::to_string(b.file_offset(k.data)) +
                               ": expected 3 numeric axes per sample, got type '" +
                               std::string(1, k.type) + "' size " + std::to_string(k.struct_size));
        }
        if (scal.empty()) scal = {1.0};
        if (scal.size() != 1 && scal.size() != 3) {
          throw ParseError(
              b.file(), 0,
              what + ": SCAL has " + std::to_string(scal.size()) + " values, expected 1 or 3");
        }
        Eigen::Vector3d inv_scale;
        for (int i = 0; i < 3; ++i) {
          const double s = scal[scal.size() == 3 ? i : 0];
          // GoPro's SCAL is stored units per physical unit, always positive; a negative one
          // would mirror an axis, and a SCAL of 1 on a raw gyro is refused by ImuLog's rates.
          if (!std::isfinite(s) || s <= 0) {
            std::ostringstream value;
            value << s;
            throw ParseError(b.file(), 0,
                             what + ": SCAL is " + value.str() + ", it must be positive");
          }
          inv_scale[i] = 1.0 / s;
        }
        // Axes: ORIN, else MTRX with ORIO, else the channel list in the stream name, else the
        // HERO5 order Z,X,Y (gpmf-parser README: "Data order Z,X,Y").
        std::optional<Eigen::Matrix3d> gopro_from_stored;
        if (orin) gopro_from_stored = FromOrin(*orin);
        if (!gopro_from_stored && orio) gopro_from_stored = FromMatrix(mtrx, *orio);
        if (!gopro_from_stored && stnm) gopro_from_stored = FromStreamName(*stnm);
        if (!gopro_from_stored) gopro_from_stored = FromOrin("ZXY");
        const Eigen::Matrix3d cam_from_stored = CamFromGoPro() * *gopro_from_stored;

        SensorBlock block;
        block.stmp_s = stmp_s;
        block.values.reserve(k.repeat);
        for (uint32_t i = 0; i < k.repeat; ++i) {
          Eigen::Vector3d raw;
          for (int a = 0; a < 3; ++a) {
            raw[a] = ReadNumber(b, k.data + uint64_t(i) * k.struct_size + a * es, k.type);
          }
          block.values.push_back(cam_from_stored * raw.cwiseProduct(inv_scale));
        }
        auto& slot = is_gyro ? out.gyro : out.accel;
        if (!slot) slot = std::move(block);  // the camera's own IMU comes first
        break;
      }
      default:
        break;
    }
  }
}

void ReadNest(const Bytes& b, uint64_t begin, uint64_t end, int depth, PayloadData& out) {
  if (depth > kMaxNesting) throw ParseError(b.file(), 0, "GPMF nested too deeply");
  for (const Klv& k : ReadKlvs(b, begin, end)) {
    if (k.type != 0) continue;
    if (k.key == FourCc("STRM")) {
      ReadStream(b, k, out);
    } else {
      ReadNest(b, k.data, k.data + k.size(), depth + 1, out);
    }
  }
}

PayloadData ReadPayload(const Bytes& b) {
  PayloadData out;
  const auto top = ReadKlvs(b, 0, b.size());
  if (top.empty() || top[0].key != FourCc("DEVC") || top[0].type != 0) {
    throw ParseError(
        b.file(), 0,
        "GPMF payload at byte " + std::to_string(b.file_offset(0)) + " does not start with a DEVC");
  }
  ReadNest(b, 0, b.size(), 0, out);
  return out;
}

// ---------------------------------------------------------------------------------------------
// MP4 boxes

struct Box {
  uint32_t type;
  uint64_t begin, end;  // the box's content, after its header
};

std::vector<Box> Children(const Bytes& b, uint64_t begin, uint64_t end) {
  std::vector<Box> boxes;
  uint64_t pos = begin;
  while (pos + 8 <= end) {
    uint64_t size = b.U32(pos);
    const uint32_t type = b.U32(pos + 4);
    uint64_t header = 8;
    if (size == 1) {
      size = b.U64(pos + 8);
      header = 16;
    } else if (size == 0) {
      size = end - pos;
    }
    if (size < header || size > end - pos) {
      throw ParseError(b.file(), 0,
                       "MP4 box '" + FourCcName(type) + "' at byte " +
                           std::to_string(b.file_offset(pos)) + " has size " +
                           std::to_string(size) + ", beyond its container");
    }
    boxes.push_back({type, pos + header, pos + size});
    pos += size;
  }
  return boxes;
}

std::optional<Box> Child(const Bytes& b, const Box& parent, uint32_t type) {
  for (const Box& c : Children(b, parent.begin, parent.end)) {
    if (c.type == type) return c;
  }
  return std::nullopt;
}

// Entry counts must fit in their box before anything is allocated for them.
uint32_t EntryCount(const Bytes& b, const Box& box, uint64_t count_pos, uint64_t entry_bytes) {
  const uint32_t n = b.U32(count_pos);
  const uint64_t first = count_pos + 4;
  if (first > box.end || uint64_t(n) * entry_bytes > box.end - first) {
    throw ParseError(b.file(), 0,
                     "MP4 '" + FourCcName(box.type) + "' at byte " +
                         std::to_string(b.file_offset(box.begin)) + " claims " + std::to_string(n) +
                         " entries, more than it holds");
  }
  return n;
}

struct PayloadRef {
  uint64_t offset, size;
  double start_s, duration_s;
};

// The gpmd payloads of the first 'meta' track that has a gpmd sample description.
std::vector<PayloadRef> FindGpmdPayloads(const Bytes& moov_bytes) {
  const Bytes& b = moov_bytes;
  const Box moov{FourCc("moov"), 0, b.size()};
  bool camm = false;  // a Google CAMM track (handler 'camm'), not read
  for (const Box& trak : Children(b, moov.begin, moov.end)) {
    if (trak.type != FourCc("trak")) continue;
    const auto mdia = Child(b, trak, FourCc("mdia"));
    if (!mdia) continue;
    const auto hdlr = Child(b, *mdia, FourCc("hdlr"));
    if (!hdlr || b.U32(hdlr->begin + 8) != FourCc("meta")) {
      camm = camm || (hdlr && b.U32(hdlr->begin + 8) == FourCc("camm"));
      continue;
    }
    const auto mdhd = Child(b, *mdia, FourCc("mdhd"));
    const auto minf = Child(b, *mdia, FourCc("minf"));
    if (!mdhd || !minf) continue;
    const auto stbl = Child(b, *minf, FourCc("stbl"));
    if (!stbl) continue;
    const auto stsd = Child(b, *stbl, FourCc("stsd"));
    if (!stsd || b.U32(stsd->begin + 4) == 0 || b.U32(stsd->begin + 12) != FourCc("gpmd")) {
      continue;  // e.g. GoPro's 'fdsc' SOS track
    }
    const uint8_t version = b.U8(mdhd->begin);
    const uint32_t timescale = b.U32(mdhd->begin + (version == 1 ? 20 : 12));
    if (timescale == 0) throw ParseError(b.file(), 0, "gpmd track has timescale 0");

    const auto stsz = Child(b, *stbl, FourCc("stsz"));
    const auto stsc = Child(b, *stbl, FourCc("stsc"));
    const auto stts = Child(b, *stbl, FourCc("stts"));
    auto stco = Child(b, *stbl, FourCc("stco"));
    const bool co64 = !stco;
    if (co64) stco = Child(b, *stbl, FourCc("co64"));
    if (!stsz || !stsc || !stts || !stco) {
      throw ParseError(b.file(), 0, "gpmd track lacks stsz, stsc, stts or stco/co64");
    }

    // Sizes.
    const uint32_t uniform_size = b.U32(stsz->begin + 4);
    const uint32_t n_samples = EntryCount(b, *stsz, stsz->begin + 8, uniform_size == 0 ? 4 : 0);
    if (n_samples > kMaxPayloads) {
      throw ParseError(
          b.file(), 0,
          "gpmd stsz claims an implausible payload count (" + std::to_string(n_samples) + ")");
    }
    std::vector<PayloadRef> refs(n_samples);
    for (uint32_t i = 0; i < n_samples; ++i) {
      refs[i].size = uniform_size != 0 ? uniform_size : b.U32(stsz->begin + 12 + 4ull * i);
    }
    // Offsets: chunks from stco/co64, samples per chunk from stsc.
    const uint32_t n_chunks = EntryCount(b, *stco, stco->begin + 4, co64 ? 8 : 4);
    const uint32_t n_runs = EntryCount(b, *stsc, stsc->begin + 4, 12);
    uint32_t sample = 0;
    for (uint32_t r = 0; r < n_runs && sample < n_samples; ++r) {
      const uint64_t e = stsc->begin + 8 + 12ull * r;
      const uint32_t first_chunk = b.U32(e), per_chunk = b.U32(e + 4);
      const uint32_t next_first = r + 1 < n_runs ? b.U32(e + 12) : n_chunks + 1;
      if (first_chunk == 0 || next_first < first_chunk) {
        throw ParseError(b.file(), 0, "gpmd stsc entries are out of order");
      }
      for (uint32_t c = first_chunk; c < next_first && c <= n_chunks && sample < n_samples; ++c) {
        uint64_t offset = co64 ? b.U64(stco->begin + 8 + 8ull * (c - 1))
                               : b.U32(stco->begin + 8 + 4ull * (c - 1));
        for (uint32_t s = 0; s < per_chunk && sample < n_samples; ++s, ++sample) {
          refs[sample].offset = offset;
          offset += refs[sample].size;
        }
      }
    }
    if (sample != n_samples) {
      throw ParseError(b.file(), 0,
                       "gpmd stsc/stco describe " + std::to_string(sample) + " of " +
                           std::to_string(n_samples) + " payloads");
    }
    // Times.
    const uint32_t n_stts = EntryCount(b, *stts, stts->begin + 4, 8);
    uint64_t ticks = 0;
    sample = 0;
    for (uint32_t r = 0; r < n_stts && sample < n_samples; ++r) {
      const uint32_t count = b.U32(stts->begin + 8 + 8ull * r);
      const uint32_t delta = b.U32(stts->begin + 12 + 8ull * r);
      for (uint32_t s = 0; s < count && sample < n_samples; ++s, ++sample) {
        refs[sample].start_s = static_cast<double>(ticks) / timescale;
        refs[sample].duration_s = static_cast<double>(delta) / timescale;
        ticks += delta;
      }
    }
    if (sample != n_samples) {
      throw ParseError(b.file(), 0,
                       "gpmd stts covers " + std::to_string(sample) + " of " +
                           std::to_string(n_samples) + " payloads");
    }
    return refs;
  }
  throw ParseError(b.file(), 0,
                   camm ? "no GPMF ('gpmd') track in this MP4; its Google CAMM track is not read "
                          "(export the gyro to CSV first)"
                        : "no GPMF ('gpmd') track in this MP4");
}

std::vector<uint8_t> ReadAt(std::ifstream& in, const std::string& file, uint64_t offset,
                            uint64_t size) {
  std::vector<uint8_t> data(size);
  in.clear();
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(size));
  if (!in)
    throw IoError(file,
                  "cannot read " + std::to_string(size) + " bytes at " + std::to_string(offset));
  return data;
}

// ---------------------------------------------------------------------------------------------
// Timing

struct TimedPayload {
  PayloadData data;
  double start_s, duration_s;
};

// Times for one sensor's samples across payloads. The rate is estimated across all payloads by a
// least-squares line through (cumulative sample count, payload start time) at every payload
// start, so per-payload jitter in the sample count (392, 399, 399, ...) does not make the sample
// spacing jump at each boundary. The end of the last payload is used only when there is a single
// payload: MP4 durations are nominal (karma.mp4's last payload holds 28 samples yet "lasts"
// 1.001 s like the others).
SensorSeries Timeline(const std::string& file, const std::vector<TimedPayload>& payloads,
                      bool gyro) {
  std::vector<double> count_at, time_at;
  SensorSeries series;
  std::vector<Eigen::Vector3d> values;
  double n = 0;
  for (const TimedPayload& p : payloads) {
    const auto& block = gyro ? p.data.gyro : p.data.accel;
    if (!block) continue;
    count_at.push_back(n);
    time_at.push_back(p.start_s);
    n += static_cast<double>(block->values.size());
    values.insert(values.end(), block->values.begin(), block->values.end());
  }
  if (values.empty()) return series;
  if (count_at.size() == 1) {
    const TimedPayload* only = nullptr;
    for (const TimedPayload& p : payloads) {
      if (gyro ? p.data.gyro.has_value() : p.data.accel.has_value()) only = &p;
    }
    count_at.push_back(n);
    time_at.push_back(only->start_s + only->duration_s);
  }

  const double m = static_cast<double>(count_at.size());
  double sc = 0, st = 0;
  for (std::size_t i = 0; i < count_at.size(); ++i) {
    sc += count_at[i];
    st += time_at[i];
  }
  const double mc = sc / m, mt = st / m;
  double scc = 0, sct = 0;
  for (std::size_t i = 0; i < count_at.size(); ++i) {
    scc += (count_at[i] - mc) * (count_at[i] - mc);
    sct += (count_at[i] - mc) * (time_at[i] - mt);
  }
  const double dt_s = scc > 0 ? sct / scc : 0;
  const double t0_s = mt - dt_s * mc;
  if (!(dt_s > 1e-7) || !std::isfinite(t0_s)) {
    throw ParseError(file, 0,
                     std::string("cannot estimate the ") + (gyro ? "GYRO" : "ACCL") +
                         " sample rate from the payload times");
  }
  series.t_ns.reserve(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    series.t_ns.push_back(std::llround((t0_s + dt_s * static_cast<double>(i)) * 1e9));
  }
  series.values = std::move(values);
  return series;
}

// An ISO media file (MP4, MOV, GoPro's LRV) starts with one of these boxes; QuickTime files may
// open with 'wide' or 'moov' rather than 'ftyp'.
bool IsMp4Box(const std::vector<uint8_t>& head) {
  for (const char* type : {"ftyp", "moov", "mdat", "free", "wide", "skip"}) {
    if (std::memcmp(head.data() + 4, type, 4) == 0) return true;
  }
  return false;
}

}  // namespace

ImuLog ReadGpmf(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(file, "cannot open GPMF file");
  in.seekg(0, std::ios::end);
  const std::streamoff end = in.tellg();
  if (end < 0) throw IoError(file, "cannot determine the file size");
  const uint64_t file_size = static_cast<uint64_t>(end);
  if (file_size < 8) throw ParseError(file, 0, "too short for GPMF or MP4");

  const std::vector<uint8_t> head = ReadAt(in, file, 0, 8);
  std::vector<TimedPayload> payloads;
  if (std::memcmp(head.data(), "DEVC", 4) == 0) {
    // A raw payload: one GPMF second, no container.
    if (file_size > kMaxPayloadBytes) throw ParseError(file, 0, "raw GPMF payload too large");
    const Bytes b(file, ReadAt(in, file, 0, file_size), 0);
    TimedPayload p{ReadPayload(b), 0.0, kRawPayloadDurationS};
    const auto& stmp = p.data.gyro ? p.data.gyro->stmp_s : std::optional<double>();
    if (stmp) p.start_s = *stmp;
    payloads.push_back(std::move(p));
  } else if (IsMp4Box(head)) {
    // Top-level boxes, read header by header so only moov is loaded.
    std::optional<Bytes> moov;
    uint64_t pos = 0;
    while (pos + 8 <= file_size) {
      const std::vector<uint8_t> h = ReadAt(in, file, pos, std::min<uint64_t>(16, file_size - pos));
      const Bytes hb(file, h, pos);
      uint64_t size = hb.U32(0), header = 8;
      const uint32_t type = hb.U32(4);
      if (size == 1) {
        size = hb.U64(8);
        header = 16;
      } else if (size == 0) {
        size = file_size - pos;
      }
      if (size < header || size > file_size - pos) {
        throw ParseError(file, 0,
                         "MP4 box '" + FourCcName(type) + "' at byte " + std::to_string(pos) +
                             " has size " + std::to_string(size) + ", past the end of the file");
      }
      if (type == FourCc("moov")) {
        if (size - header > kMaxMoovBytes) throw ParseError(file, 0, "MP4 moov box too large");
        moov.emplace(file, ReadAt(in, file, pos + header, size - header), pos + header);
        break;
      }
      pos += size;
    }
    if (!moov) throw ParseError(file, 0, "MP4 has no moov box");
    for (const PayloadRef& r : FindGpmdPayloads(*moov)) {
      if (r.size > kMaxPayloadBytes || r.offset > file_size || r.size > file_size - r.offset) {
        throw ParseError(file, 0,
                         "GPMF payload at byte " + std::to_string(r.offset) + " of " +
                             std::to_string(r.size) + " bytes lies outside the file");
      }
      const Bytes b(file, ReadAt(in, file, r.offset, r.size), r.offset);
      payloads.push_back({ReadPayload(b), r.start_s, r.duration_s});
    }
  } else {
    throw ParseError(file, 0,
                     "neither an MP4/MOV ('ftyp', 'moov', ...) nor a raw GPMF payload ('DEVC')");
  }

  SensorSeries gyro = Timeline(file, payloads, true);
  SensorSeries accel = Timeline(file, payloads, false);
  if (gyro.size() < 2) {
    throw ParseError(file, 0,
                     "needs at least two GYRO samples, has " + std::to_string(gyro.size()));
  }
  try {
    return ImuLog(std::move(gyro), std::move(accel), {}, file);
  } catch (const std::invalid_argument& e) {
    throw ParseError(file, 0, e.what());
  }
}

}  // namespace unshake
