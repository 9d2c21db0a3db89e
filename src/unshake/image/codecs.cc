#include "unshake/image/codecs.h"

#include <jpeglib.h>
#include <libdeflate.h>
#include <png.h>
#include <tiffio.h>

#include <cctype>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "unshake/util/errors.h"
#include "unshake/util/memory_budget.h"

namespace unshake {

namespace {

// The largest image decoded (MaxImagePixels), checked from the header before any pixel is
// allocated: a forged header (a 30k x 30k PNG, a 1-bit TIFF bomb) would otherwise take gigabytes
// before its data is found missing.

// False if a w x h image may be decoded, else true with why in `why` (a plain buffer: the
// decoders' setjmp functions may hold no C++ objects).
bool Oversize(uint64_t w, uint64_t h, char* why, std::size_t why_size) {
  const double max_pixels = MaxImagePixels();
  if (static_cast<double>(w) * static_cast<double>(h) <= max_pixels && w <= (1u << 20) &&
      h <= (1u << 20)) {
    return false;
  }
  std::snprintf(why, why_size,
                "%llu x %llu px is over the limit of %.0f MP (%.1f GB memory budget, "
                "--memory-budget)",
                static_cast<unsigned long long>(w), static_cast<unsigned long long>(h),
                max_pixels / 1e6, MemoryBudgetBytes() / 1e9);
  return true;
}

// libpng and libjpeg report errors by longjmp. Every function that calls setjmp below keeps
// its C++ objects in the caller and writes them only through pointers, so the jump skips no
// destructor and leaves no stale register copy.

struct File {
  std::FILE* f = nullptr;
  File(const std::filesystem::path& path, const char* mode) : f(std::fopen(path.c_str(), mode)) {}
  ~File() {
    if (f) std::fclose(f);
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
};

// ---- PNG ----

struct PngMessage {
  char text[256] = {};
};

void PngError(png_structp png, png_const_charp message) {
  auto* m = static_cast<PngMessage*>(png_get_error_ptr(png));
  std::snprintf(m->text, sizeof m->text, "%s", message);
  png_longjmp(png, 1);
}

void PngWarning(png_structp, png_const_charp) {}

// Reads the PNG into *out; false with *message set on a libpng error.
bool ReadPngInto(std::FILE* f, png_structp png, png_infop info, cv::Mat* out,
                 std::vector<png_bytep>* rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, f);
  png_read_info(png, info);
  char oversize[128];
  if (Oversize(png_get_image_width(png, info), png_get_image_height(png, info), oversize,
               sizeof oversize)) {
    png_error(png, oversize);  // (returns through setjmp)
  }
  const int color = png_get_color_type(png, info), depth = png_get_bit_depth(png, info);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (color & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
  if (depth == 16) png_set_swap(png);  // PNG is big-endian
  if ((color & PNG_COLOR_MASK_COLOR) || color == PNG_COLOR_TYPE_PALETTE) png_set_bgr(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int channels = png_get_channels(png, info);
  const int cv_depth = png_get_bit_depth(png, info) == 16 ? CV_16U : CV_8U;
  out->create(static_cast<int>(png_get_image_height(png, info)),
              static_cast<int>(png_get_image_width(png, info)), CV_MAKETYPE(cv_depth, channels));
  rows->resize(out->rows);
  for (int y = 0; y < out->rows; ++y) (*rows)[y] = out->ptr<png_byte>(y);
  png_read_image(png, rows->data());
  png_read_end(png, nullptr);
  return true;
}

// libpng allocates (and zeroes) an ancillary chunk's whole length before reading it, and this
// libpng applies png_set_chunk_malloc_max to IDAT only: a 2 GB length in an 80-byte file took
// 2.1 GB. Every chunk's length is checked against the file and 16 MB (IDAT: the file) first.
void RequirePngChunksFit(std::FILE* f, const std::string& path) {
  std::fseek(f, 0, SEEK_END);
  const long size = std::ftell(f);
  long pos = 8;
  unsigned char head[8];
  while (pos + 8 <= size && std::fseek(f, pos, SEEK_SET) == 0 && std::fread(head, 1, 8, f) == 8) {
    const uint32_t length =
        (uint32_t{head[0]} << 24) | (uint32_t{head[1]} << 16) | (uint32_t{head[2]} << 8) | head[3];
    const bool idat = std::memcmp(head + 4, "IDAT", 4) == 0;
    if (length > size - pos - 12 || (!idat && length > (16u << 20))) {
      throw IoError(path, "not a readable PNG: a chunk at byte " + std::to_string(pos) +
                              " claims " + std::to_string(length) + " bytes (the file has " +
                              std::to_string(size) + ")");
    }
    if (std::memcmp(head + 4, "IEND", 4) == 0) break;
    pos += 12 + static_cast<long>(length);
  }
  std::rewind(f);
}

cv::Mat ReadPng(std::FILE* f, const std::string& path) {
  RequirePngChunksFit(f, path);
  PngMessage message;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &message, PngError, PngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    throw IoError(path, "out of memory reading the PNG");
  }
  // An ancillary chunk (text, ICC, EXIF) is read whole into memory: a forged length of 2 GB
  // took 2 GB before the file was found short. None is near 16 MB; the pixels are bounded by
  // the image limit (Oversize), not by this.
  png_set_chunk_malloc_max(png, 16 << 20);
  png_set_chunk_cache_max(png, 1000);  // at most 1000 unknown/text chunks
  cv::Mat out;
  std::vector<png_bytep> rows;
  const bool ok = ReadPngInto(f, png, info, &out, &rows);
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok) throw IoError(path, std::string("not a readable PNG: ") + message.text);
  return out;
}

// PNG writing without libpng: rows Sub-filtered in parallel, then one zlib stream from
// libdeflate at level 1, several times faster than libpng + zlib at level 1 with all filters
// (the single-threaded tail of every `unshake deconvolve`; docs/benchmarks.md).
void PutBigEndian(std::vector<unsigned char>& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<unsigned char>(v >> s));
}

void PutChunk(std::FILE* f, const char* type, const unsigned char* data, std::size_t size) {
  std::vector<unsigned char> head;
  PutBigEndian(head, static_cast<uint32_t>(size));
  head.insert(head.end(), type, type + 4);
  uint32_t crc = libdeflate_crc32(0, type, 4);
  if (size > 0) crc = libdeflate_crc32(crc, data, size);  // (a null buffer resets it)
  std::vector<unsigned char> tail;
  PutBigEndian(tail, crc);
  std::fwrite(head.data(), 1, head.size(), f);
  if (size > 0) std::fwrite(data, 1, size, f);
  std::fwrite(tail.data(), 1, tail.size(), f);
}

void WritePng(std::FILE* f, const cv::Mat& image, const std::string& path) {
  const int channels = image.channels(), bytes = static_cast<int>(image.elemSize1());
  const int pixel = channels * bytes;  // the Sub filter's distance
  const std::size_t row_bytes = static_cast<std::size_t>(image.cols) * pixel;
  std::vector<unsigned char> raw(image.rows * (row_bytes + 1));
#pragma omp parallel for schedule(static)
  for (int y = 0; y < image.rows; ++y) {
    unsigned char* out = raw.data() + y * (row_bytes + 1);
    out[0] = 1;  // Sub
    ++out;
    const unsigned char* src = image.ptr<unsigned char>(y);
    // PNG stores RGB and big-endian samples; OpenCV holds BGR in host (little-endian) order.
    for (int x = 0; x < image.cols; ++x) {
      for (int c = 0; c < channels; ++c) {
        const int from = channels == 3 ? 2 - c : 0;
        for (int b = 0; b < bytes; ++b) {
          out[x * pixel + c * bytes + b] = src[x * pixel + from * bytes + (bytes - 1 - b)];
        }
      }
    }
    for (std::size_t i = row_bytes; i-- > static_cast<std::size_t>(pixel);)
      out[i] -= out[i - pixel];
  }
  libdeflate_compressor* compressor = libdeflate_alloc_compressor(1);
  if (compressor == nullptr) throw IoError(path, "out of memory writing the PNG");
  std::vector<unsigned char> packed(libdeflate_zlib_compress_bound(compressor, raw.size()));
  const std::size_t size =
      libdeflate_zlib_compress(compressor, raw.data(), raw.size(), packed.data(), packed.size());
  libdeflate_free_compressor(compressor);
  if (size == 0) throw IoError(path, "could not compress the PNG");
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::fwrite(kSignature, 1, 8, f);
  std::vector<unsigned char> header;
  PutBigEndian(header, static_cast<uint32_t>(image.cols));
  PutBigEndian(header, static_cast<uint32_t>(image.rows));
  header.push_back(static_cast<unsigned char>(8 * bytes));
  header.push_back(channels == 3 ? 2 : 0);  // colour type: RGB or gray
  header.insert(header.end(), {0, 0, 0});   // deflate, adaptive filters, no interlace
  PutChunk(f, "IHDR", header.data(), header.size());
  PutChunk(f, "IDAT", packed.data(), size);
  PutChunk(f, "IEND", nullptr, 0);
}

// ---- JPEG ----

struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char text[JMSG_LENGTH_MAX] = {};
};

void JpegExit(j_common_ptr c) {
  auto* e = reinterpret_cast<JpegError*>(c->err);
  c->err->format_message(c, e->text);
  std::longjmp(e->jump, 1);
}

void JpegSilent(j_common_ptr, int) {}

// Adobe's inverted CMYK, as OpenCV converts it.
void CmykToBgr(const unsigned char* cmyk, unsigned char* bgr, int n) {
  for (int i = 0; i < n; ++i, cmyk += 4, bgr += 3) {
    const int k = cmyk[3];
    bgr[2] = static_cast<unsigned char>(k - ((255 - cmyk[0]) * k >> 8));
    bgr[1] = static_cast<unsigned char>(k - ((255 - cmyk[1]) * k >> 8));
    bgr[0] = static_cast<unsigned char>(k - ((255 - cmyk[2]) * k >> 8));
  }
}

bool ReadJpegInto(std::FILE* f, jpeg_decompress_struct* d, JpegError* err, cv::Mat* out,
                  std::vector<unsigned char>* cmyk_row) {
  if (setjmp(err->jump)) return false;
  jpeg_create_decompress(d);
  jpeg_stdio_src(d, f);
  jpeg_read_header(d, TRUE);
  if (Oversize(d->image_width, d->image_height, err->text, sizeof err->text)) return false;
  const bool cmyk = d->jpeg_color_space == JCS_CMYK || d->jpeg_color_space == JCS_YCCK;
  d->out_color_space = d->num_components == 1 ? JCS_GRAYSCALE : cmyk ? JCS_CMYK : JCS_EXT_BGR;
  jpeg_start_decompress(d);
  out->create(static_cast<int>(d->output_height), static_cast<int>(d->output_width),
              d->num_components == 1 ? CV_8UC1 : CV_8UC3);
  if (cmyk) cmyk_row->resize(static_cast<std::size_t>(out->cols) * 4);
  while (d->output_scanline < d->output_height) {
    const int y = static_cast<int>(d->output_scanline);
    JSAMPROW row = cmyk ? cmyk_row->data() : out->ptr<unsigned char>(y);
    jpeg_read_scanlines(d, &row, 1);
    if (cmyk) CmykToBgr(cmyk_row->data(), out->ptr<unsigned char>(y), out->cols);
  }
  jpeg_finish_decompress(d);
  return true;
}

cv::Mat ReadJpeg(std::FILE* f, const std::string& path) {
  jpeg_decompress_struct d;
  JpegError err;
  d.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = JpegExit;
  err.mgr.emit_message = JpegSilent;
  cv::Mat out;
  std::vector<unsigned char> cmyk_row;
  const bool ok = ReadJpegInto(f, &d, &err, &out, &cmyk_row);
  jpeg_destroy_decompress(&d);
  if (!ok) throw IoError(path, std::string("not a readable JPEG: ") + err.text);
  return out;
}

bool WriteJpegFrom(std::FILE* f, jpeg_compress_struct* c, JpegError* err, const cv::Mat& image,
                   int quality) {
  if (setjmp(err->jump)) return false;
  jpeg_create_compress(c);
  jpeg_stdio_dest(c, f);
  c->image_width = static_cast<JDIMENSION>(image.cols);
  c->image_height = static_cast<JDIMENSION>(image.rows);
  c->input_components = image.channels();
  c->in_color_space = image.channels() == 3 ? JCS_EXT_BGR : JCS_GRAYSCALE;
  jpeg_set_defaults(c);
  jpeg_set_quality(c, quality, TRUE);
  jpeg_start_compress(c, TRUE);
  while (c->next_scanline < c->image_height) {
    JSAMPROW row =
        const_cast<JSAMPROW>(image.ptr<unsigned char>(static_cast<int>(c->next_scanline)));
    jpeg_write_scanlines(c, &row, 1);
  }
  jpeg_finish_compress(c);
  return true;
}

void WriteJpeg(std::FILE* f, const cv::Mat& image, int quality, const std::string& path) {
  Require(image.depth() == CV_8U, path + ": JPEG holds only 8 bits");
  jpeg_compress_struct c;
  JpegError err;
  c.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = JpegExit;
  err.mgr.emit_message = JpegSilent;
  const bool ok = WriteJpegFrom(f, &c, &err, image, quality);
  jpeg_destroy_compress(&c);
  if (!ok) throw IoError(path, std::string("could not write the JPEG: ") + err.text);
}

// ---- PNM (P2/P3 text, P5/P6 binary gray and RGB; the tests write small ones by hand) ----

// The next header number; skips white space and # comments. -1 at a malformed header.
long PnmNumber(std::FILE* f) {
  int c = std::fgetc(f);
  while (c == '#' || std::isspace(c)) {
    if (c == '#') {
      while (c != '\n' && c != EOF) c = std::fgetc(f);
    }
    c = std::fgetc(f);
  }
  if (!std::isdigit(c)) return -1;
  long v = 0;
  while (std::isdigit(c) && v < (1L << 20)) {
    v = v * 10 + (c - '0');
    c = std::fgetc(f);
  }
  return v;  // (the one white-space character after it is consumed)
}

cv::Mat ReadPnm(std::FILE* f, const std::string& path) {
  const int kind = (std::fgetc(f), std::fgetc(f)) - '0';
  const long width = PnmNumber(f), height = PnmNumber(f), maxval = PnmNumber(f);
  if (kind < 2 || kind > 6 || kind == 4 || width <= 0 || height <= 0 || maxval <= 0 ||
      maxval > 65535 || width > (1 << 16) || height > (1 << 16)) {
    throw IoError(path, "not a readable PNM (P2, P3, P5 or P6)");
  }
  char oversize[160];
  if (Oversize(static_cast<uint64_t>(width), static_cast<uint64_t>(height), oversize,
               sizeof oversize)) {
    throw IoError(path, oversize);
  }
  const int channels = kind == 3 || kind == 6 ? 3 : 1;
  const bool wide = maxval > 255;
  cv::Mat out(static_cast<int>(height), static_cast<int>(width),
              CV_MAKETYPE(wide ? CV_16U : CV_8U, channels));
  const bool text = kind <= 3;
  for (int y = 0; y < out.rows; ++y) {
    for (int x = 0; x < out.cols; ++x) {
      for (int c = 0; c < channels; ++c) {
        long v;
        if (text) {
          v = PnmNumber(f);
        } else {
          v = std::fgetc(f);
          if (wide && v >= 0) v = v << 8 | std::fgetc(f);  // big-endian
        }
        if (v < 0 || v > maxval) throw IoError(path, "truncated or corrupt PNM data");
        const int ch = channels == 3 ? 2 - c : 0;  // RGB -> BGR
        if (wide) {
          out.ptr<uint16_t>(y)[x * channels + ch] = static_cast<uint16_t>(v);
        } else {
          out.ptr<uint8_t>(y)[x * channels + ch] = static_cast<uint8_t>(v);
        }
      }
    }
  }
  return out;
}

// ---- TIFF (libtiff reports errors by return values) ----

struct Tiff {
  TIFF* t;
  Tiff(const std::filesystem::path& path, const char* mode) : t(TIFFOpen(path.c_str(), mode)) {}
  ~Tiff() {
    if (t) TIFFClose(t);
  }
  Tiff(const Tiff&) = delete;
  Tiff& operator=(const Tiff&) = delete;
};

cv::Mat ReadTiff(const std::filesystem::path& path) {
  TIFFSetErrorHandler(nullptr);
  TIFFSetWarningHandler(nullptr);
  Tiff tiff(path, "r");
  TIFF* t = tiff.t;
  if (t == nullptr) throw IoError(path.string(), "not a readable TIFF");
  uint32_t width = 0, height = 0;
  uint16_t spp = 1, bps = 8, format = SAMPLEFORMAT_UINT, planar = PLANARCONFIG_CONTIG,
           photometric = PHOTOMETRIC_MINISBLACK;
  TIFFGetField(t, TIFFTAG_IMAGEWIDTH, &width);
  TIFFGetField(t, TIFFTAG_IMAGELENGTH, &height);
  TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFGetFieldDefaulted(t, TIFFTAG_BITSPERSAMPLE, &bps);
  TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLEFORMAT, &format);
  TIFFGetFieldDefaulted(t, TIFFTAG_PLANARCONFIG, &planar);
  TIFFGetField(t, TIFFTAG_PHOTOMETRIC, &photometric);
  if (width == 0 || height == 0) throw IoError(path.string(), "empty TIFF");
  char oversize[128];
  if (Oversize(width, height, oversize, sizeof oversize)) throw IoError(path.string(), oversize);
  const bool gray = photometric == PHOTOMETRIC_MINISBLACK && spp >= 1 && spp <= 2;
  const bool rgb = photometric == PHOTOMETRIC_RGB && spp >= 3;
  const bool plain = !TIFFIsTiled(t) && planar == PLANARCONFIG_CONTIG && (gray || rgb) &&
                     ((format == SAMPLEFORMAT_UINT && (bps == 8 || bps == 16)) ||
                      (format == SAMPLEFORMAT_IEEEFP && bps == 32));
  const int channels = gray ? 1 : 3;
  if (!plain) {  // anything else through libtiff's 8-bit RGBA path
    std::vector<uint32_t> rgba(static_cast<std::size_t>(width) * height);
    if (!TIFFReadRGBAImageOriented(t, width, height, rgba.data(), ORIENTATION_TOPLEFT, 0)) {
      throw IoError(path.string(), "unsupported TIFF layout");
    }
    cv::Mat out(static_cast<int>(height), static_cast<int>(width), CV_8UC3);
    for (int y = 0; y < out.rows; ++y) {
      unsigned char* dst = out.ptr<unsigned char>(y);
      const uint32_t* src = rgba.data() + static_cast<std::size_t>(y) * width;
      for (int x = 0; x < out.cols; ++x) {
        dst[3 * x] = static_cast<unsigned char>(TIFFGetB(src[x]));
        dst[3 * x + 1] = static_cast<unsigned char>(TIFFGetG(src[x]));
        dst[3 * x + 2] = static_cast<unsigned char>(TIFFGetR(src[x]));
      }
    }
    return out;
  }
  const int depth = bps == 8 ? CV_8U : bps == 16 ? CV_16U : CV_32F;
  cv::Mat out(static_cast<int>(height), static_cast<int>(width), CV_MAKETYPE(depth, channels));
  std::vector<unsigned char> line(TIFFScanlineSize(t));
  const std::size_t bytes = bps / 8;
  for (int y = 0; y < out.rows; ++y) {
    if (TIFFReadScanline(t, line.data(), static_cast<uint32_t>(y)) < 0) {
      throw IoError(path.string(), "corrupt TIFF data");
    }
    unsigned char* dst = out.ptr<unsigned char>(y);
    for (int x = 0; x < out.cols; ++x) {
      for (int c = 0; c < channels; ++c) {
        const int from = channels == 3 ? 2 - c : 0;  // RGB -> BGR
        std::memcpy(dst + (x * channels + c) * bytes, line.data() + (x * spp + from) * bytes,
                    bytes);
      }
    }
  }
  return out;
}

void WriteTiff(const std::filesystem::path& path, const cv::Mat& image, const std::string& name) {
  TIFFSetErrorHandler(nullptr);
  TIFFSetWarningHandler(nullptr);
  Tiff tiff(path, "w");
  TIFF* t = tiff.t;
  if (t == nullptr) throw IoError(name, "could not write the TIFF");
  const int channels = image.channels(), bytes = static_cast<int>(image.elemSize1());
  TIFFSetField(t, TIFFTAG_IMAGEWIDTH, static_cast<uint32_t>(image.cols));
  TIFFSetField(t, TIFFTAG_IMAGELENGTH, static_cast<uint32_t>(image.rows));
  TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, static_cast<uint16_t>(channels));
  TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, static_cast<uint16_t>(8 * bytes));
  TIFFSetField(t, TIFFTAG_PHOTOMETRIC, channels == 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK);
  TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  TIFFSetField(t, TIFFTAG_COMPRESSION, COMPRESSION_LZW);
  TIFFSetField(t, TIFFTAG_PREDICTOR, PREDICTOR_HORIZONTAL);
  TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, TIFFDefaultStripSize(t, 0));
  std::vector<unsigned char> line(static_cast<std::size_t>(image.cols) * channels * bytes);
  for (int y = 0; y < image.rows; ++y) {
    const unsigned char* src = image.ptr<unsigned char>(y);
    for (int x = 0; x < image.cols; ++x) {
      for (int c = 0; c < channels; ++c) {
        const int from = channels == 3 ? 2 - c : 0;  // BGR -> RGB
        std::memcpy(line.data() + (x * channels + c) * bytes, src + (x * channels + from) * bytes,
                    bytes);
      }
    }
    if (TIFFWriteScanline(t, line.data(), static_cast<uint32_t>(y), 0) < 0) {
      throw IoError(name, "could not write the TIFF");
    }
  }
  if (!TIFFFlush(t)) throw IoError(name, "could not write the TIFF");
}

}  // namespace

ImageFormat FormatFromExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(c));
  if (ext == ".png") return ImageFormat::kPng;
  if (ext == ".jpg" || ext == ".jpeg") return ImageFormat::kJpeg;
  if (ext == ".tif" || ext == ".tiff") return ImageFormat::kTiff;
  throw IoError(path.string(), "unknown image extension (use .png, .jpg or .tif)");
}

namespace {
enum class Signature { kPng, kJpeg, kTiff, kPnm, kUnknown };

// The container named by a file's first bytes.
Signature ReadSignature(std::FILE* f) {
  unsigned char magic[8] = {};
  const std::size_t n = std::fread(magic, 1, sizeof magic, f);
  std::rewind(f);
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (n == 8 && std::memcmp(magic, kPng, 8) == 0) return Signature::kPng;
  if (n >= 3 && magic[0] == 0xff && magic[1] == 0xd8 && magic[2] == 0xff) return Signature::kJpeg;
  if (n >= 3 && magic[0] == 'P' && magic[1] >= '2' && magic[1] <= '6' && std::isspace(magic[2])) {
    return Signature::kPnm;
  }
  if (n >= 4 && ((magic[0] == 'I' && magic[1] == 'I' && magic[2] == 42 && magic[3] == 0) ||
                 (magic[0] == 'M' && magic[1] == 'M' && magic[2] == 0 && magic[3] == 42))) {
    return Signature::kTiff;
  }
  return Signature::kUnknown;
}
}  // namespace

cv::Mat ReadEncodedImage(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw IoError(path.string(), "no such file");
  File file(path, "rb");
  if (file.f == nullptr) throw IoError(path.string(), "cannot open");
  switch (ReadSignature(file.f)) {
    case Signature::kPng:
      return ReadPng(file.f, path.string());
    case Signature::kJpeg:
      return ReadJpeg(file.f, path.string());
    case Signature::kPnm:
      return ReadPnm(file.f, path.string());
    case Signature::kTiff:
      return ReadTiff(path);
    case Signature::kUnknown:
      break;
  }
  throw IoError(path.string(), "not a readable image (PNG, JPEG or TIFF)");
}

std::optional<ImageFormat> StoredImageFormat(const std::filesystem::path& path) {
  File file(path, "rb");
  if (file.f == nullptr) return std::nullopt;
  switch (ReadSignature(file.f)) {
    case Signature::kPng:
      return ImageFormat::kPng;
    case Signature::kJpeg:
      return ImageFormat::kJpeg;
    case Signature::kTiff:
      return ImageFormat::kTiff;
    default:
      return std::nullopt;
  }
}

void WriteEncodedImage(const std::filesystem::path& path, const cv::Mat& image, ImageFormat format,
                       int jpeg_quality) {
  Require(image.depth() == CV_8U || image.depth() == CV_16U,
          "image files hold 8- or 16-bit samples");
  Require(image.channels() == 1 || image.channels() == 3, "image files hold 1 or 3 channels");
  Require(!image.empty(), "cannot write an empty image");
  if (format == ImageFormat::kTiff) return WriteTiff(path, image, path.string());
  File file(path, "wb");
  if (file.f == nullptr) throw IoError(path.string(), "could not write the image");
  if (format == ImageFormat::kPng) {
    WritePng(file.f, image, path.string());
  } else {
    WriteJpeg(file.f, image, jpeg_quality, path.string());
  }
  if (std::fflush(file.f) != 0 || std::ferror(file.f)) {
    throw IoError(path.string(), "could not write the image");
  }
}

}  // namespace unshake
