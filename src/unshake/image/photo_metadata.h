// A photo's own metadata (EXIF, IPTC, XMP, ICC), through Exiv2: what the camera recorded of the
// exposure, and carrying it over to the deblurred photo.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace unshake {

struct PhotoMetadata {
  std::optional<double> exposure_s;         // Exif.Photo.ExposureTime
  std::optional<double> focal_length_35mm;  // Exif.Photo.FocalLengthIn35mmFilm, mm
  std::string make, model;                  // Exif.Image.Make / Model
  int orientation = 1;                      // Exif.Image.Orientation (1: as stored)
};

// What the file's EXIF says; empty fields where it has none, or no EXIF, or Exiv2 cannot read
// it (metadata is never a reason to refuse a photo). Values beyond physical sense (an exposure
// outside (0, 60] s) are left out.
PhotoMetadata ReadPhotoMetadata(const std::filesystem::path& path);

// Writes `from`'s EXIF, IPTC, XMP and ICC profile into the image file `to` (the orientation tag
// stays: the pixels keep their stored orientation). Throws IoError where `to` cannot be
// written; a `from` without metadata leaves `to` as it is.
void CopyPhotoMetadata(const std::filesystem::path& from, const std::filesystem::path& to);

}  // namespace unshake
