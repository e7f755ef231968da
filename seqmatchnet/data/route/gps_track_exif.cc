// read_exif_track (gps_track.h): the GPS positions and capture times in images' EXIF, through
// exiv2 (0.27).
#include <exiv2/exiv2.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <mutex>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/route/gps_track.h"
#include "seqmatchnet/data/route/route_text.h"
#include "seqmatchnet/data/route/utm.h"

namespace seqmatchnet {

namespace {

// exiv2 prints its warnings to stderr; every failure here becomes a UserError instead. Its XMP
// toolkit must be initialised once, before any thread uses it (its documentation asks for it).
void prepare_exiv2() {
  static std::once_flag once;
  std::call_once(once, [] {
    Exiv2::LogMsg::setLevel(Exiv2::LogMsg::mute);
    Exiv2::XmpParser::initialize();
  });
}

// Reads the EXIF tags of one image, wording every problem with its file.
class ExifReader {
 public:
  ExifReader(std::string file, const Exiv2::ExifData& exif) : file_(std::move(file)), exif_(exif) {}

  const Exiv2::Exifdatum* find(const std::string& key) const {
    const auto it = exif_.findKey(Exiv2::ExifKey(key));
    return it == exif_.end() ? nullptr : &*it;
  }

  // A tag's text, trimmed of blanks and the NUL padding some cameras leave; "" when absent.
  std::string text(const std::string& key) const {
    const Exiv2::Exifdatum* d = find(key);
    if (d == nullptr) return "";
    std::string s = d->toString();
    s.erase(std::remove(s.begin(), s.end(), '\0'), s.end());
    return trimmed(s);
  }

  // GPSLatitude / GPSLongitude as signed degrees: three rationals (d, m, s) and the reference
  // letter that makes it negative.
  double degrees(const std::string& name, char positive, char negative) const {
    const Exiv2::Exifdatum* d = find("Exif.GPSInfo." + name);
    const std::string tag = "EXIF " + name;
    if (d->count() != 3) {
      fail(tag + " has " + std::to_string(d->count()) + " values, expected 3 (degrees, minutes, seconds)");
    }
    double v = 0;
    const double scale[3] = {1, 60, 3600};
    const auto* unsigned_values = dynamic_cast<const Exiv2::URationalValue*>(&d->value());
    for (long i = 0; i < 3; ++i) {
      // URational read as it is: toRational would squeeze a numerator above 2^31 into an int32.
      double numerator = 0, denominator = 0;
      if (unsigned_values != nullptr) {
        numerator = unsigned_values->value_[static_cast<size_t>(i)].first;
        denominator = unsigned_values->value_[static_cast<size_t>(i)].second;
      } else {
        const Exiv2::Rational r = d->toRational(i);
        numerator = r.first;
        denominator = r.second;
      }
      if (denominator == 0) fail(tag + " value " + std::to_string(i + 1) + " has a zero denominator");
      v += numerator / denominator / scale[i];
    }
    const std::string ref = text("Exif.GPSInfo." + name + "Ref");
    const std::string expected = std::string(1, positive) + " or " + negative;
    if (ref.empty()) fail(tag + " without " + name + "Ref (expected " + expected + ")");
    const char letter = static_cast<char>(std::toupper(static_cast<unsigned char>(ref[0])));
    if (ref.size() != 1 || (letter != positive && letter != negative)) {
      fail(tag + "Ref is '" + ref + "', expected " + expected);
    }
    return letter == negative ? -v : v;
  }

  // DateTimeOriginal (+ SubSecTimeOriginal, OffsetTimeOriginal) as seconds since the epoch;
  // NaN when the image has none.
  double time() const {
    const std::string stamp = text("Exif.Photo.DateTimeOriginal");
    if (stamp.empty() || stamp.find_first_not_of("0: ") == std::string::npos) return NAN;  // "0000:00:00 00:00:00"
    std::string iso = stamp;
    const bool shaped = iso.size() == 19 && iso[4] == ':' && iso[7] == ':' && iso[10] == ' ';
    if (shaped) iso[4] = iso[7] = '-';
    const std::string subsec = text("Exif.Photo.SubSecTimeOriginal");
    if (!subsec.empty()) iso += "." + subsec;
    iso += text("Exif.Photo.OffsetTimeOriginal");
    double t = 0;
    if (!shaped || !parse_iso8601_seconds(iso, &t)) {
      fail("EXIF DateTimeOriginal is '" + stamp + "'" + (subsec.empty() ? "" : " with SubSecTimeOriginal '" + subsec + "'") +
           ", expected YYYY:MM:DD HH:MM:SS");
    }
    return t;
  }

  [[noreturn]] void fail(const std::string& what) const { throw UserError(file_ + ": " + what); }

 private:
  std::string file_;
  const Exiv2::ExifData& exif_;
};

}  // namespace

GpsTrack read_exif_track(const std::vector<std::string>& image_files, int utm_zone) {
  if (image_files.empty()) throw UserError("no images to read EXIF positions from");
  prepare_exiv2();
  GpsTrack track;
  const std::string folder = std::filesystem::path(image_files.front()).parent_path().string();
  track.source = "EXIF of " + std::to_string(image_files.size()) + " images in " + (folder.empty() ? "." : folder);
  track.projected = true;
  track.has_images = true;
  track.has_times = true;
  UtmProjector projector(utm_zone);
  for (const std::string& file : image_files) {
    std::error_code ec;
    if (!std::filesystem::exists(file, ec)) throw UserError(file + ": file not found");
    GpsFix fix;
    fix.image = std::filesystem::path(file).filename().string();
    double lat = 0, lon = 0;
    try {
      const auto image = Exiv2::ImageFactory::open(file);
      image->readMetadata();
      const ExifReader exif(file, image->exifData());
      if (exif.find("Exif.GPSInfo.GPSLatitude") == nullptr || exif.find("Exif.GPSInfo.GPSLongitude") == nullptr) {
        exif.fail("no EXIF GPS position (expected GPSLatitude and GPSLongitude when positions come from the images' EXIF)");
      }
      lat = exif.degrees("GPSLatitude", 'N', 'S');
      lon = exif.degrees("GPSLongitude", 'E', 'W');
      fix.t = exif.time();
    } catch (const Exiv2::AnyError& e) {
      std::string reason = e.what();
      std::replace(reason.begin(), reason.end(), '\n', ' ');
      throw UserError(file + ": cannot read its metadata: " + reason);
    }
    const UtmPosition p = projector.project(lat, lon, file);
    fix.easting = p.easting;
    fix.northing = p.northing;
    if (std::isnan(fix.t)) track.has_times = false;
    track.fixes.push_back(std::move(fix));
  }
  track.zone = projector.zone();
  track.north = projector.north();
  return track;
}

}  // namespace seqmatchnet
