#include "unshake/image/photo_metadata.h"

#include <exiv2/exiv2.hpp>

#include "unshake/util/errors.h"

namespace unshake {

namespace {

// Exiv2 prints its warnings itself; unshake reports what matters in one line.
void Quiet() {
  static const bool muted = [] {
    Exiv2::LogMsg::setLevel(Exiv2::LogMsg::mute);
    return true;
  }();
  (void)muted;
}

std::optional<double> Number(const Exiv2::ExifData& exif, const char* key) {
  const auto it = exif.findKey(Exiv2::ExifKey(key));
  if (it == exif.end() || it->count() == 0) return std::nullopt;
  const Exiv2::Rational r = it->toRational();
  if (r.second == 0) return std::nullopt;
  return static_cast<double>(r.first) / r.second;
}

std::string Text(const Exiv2::ExifData& exif, const char* key) {
  const auto it = exif.findKey(Exiv2::ExifKey(key));
  return it == exif.end() ? std::string() : it->toString();
}

}  // namespace

PhotoMetadata ReadPhotoMetadata(const std::filesystem::path& path) {
  Quiet();
  PhotoMetadata m;
  try {
    auto image = Exiv2::ImageFactory::open(path.string());
    image->readMetadata();
    const Exiv2::ExifData& exif = image->exifData();
    if (exif.empty()) return m;
    const std::optional<double> exposure = Number(exif, "Exif.Photo.ExposureTime");
    if (exposure && *exposure > 0 && *exposure <= 60) m.exposure_s = exposure;
    const std::optional<double> focal = Number(exif, "Exif.Photo.FocalLengthIn35mmFilm");
    if (focal && *focal > 1 && *focal < 5000) m.focal_length_35mm = focal;
    m.make = Text(exif, "Exif.Image.Make");
    m.model = Text(exif, "Exif.Image.Model");
    const std::optional<double> orientation = Number(exif, "Exif.Image.Orientation");
    if (orientation && *orientation >= 1 && *orientation <= 8)
      m.orientation = static_cast<int>(*orientation);
  } catch (const Exiv2::AnyError&) {
    return {};
  }
  return m;
}

void CopyPhotoMetadata(const std::filesystem::path& from, const std::filesystem::path& to) {
  Quiet();
  std::unique_ptr<Exiv2::Image> source;
  try {
    source = Exiv2::ImageFactory::open(from.string());
    source->readMetadata();
  } catch (const Exiv2::AnyError&) {
    return;  // nothing to carry over
  }
  if (source->exifData().empty() && source->xmpData().empty() && source->iptcData().empty() &&
      !source->iccProfileDefined()) {
    return;
  }
  try {
    auto target = Exiv2::ImageFactory::open(to.string());
    target->readMetadata();
    target->setExifData(source->exifData());
    target->setIptcData(source->iptcData());
    target->setXmpData(source->xmpData());
    if (source->iccProfileDefined()) target->setIccProfile(*source->iccProfile());
    target->writeMetadata();
  } catch (const Exiv2::AnyError& e) {
    throw IoError(to.string(), std::string("cannot write the photo's metadata: ") + e.what());
  }
}

}  // namespace unshake
