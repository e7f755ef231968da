// parse_iso8601 and the CSV track reader (gps_track.h). GPX and EXIF are gps_track_gpx.cc and
// gps_track_exif.cc.
#include "seqmatchnet/data/route/gps_track.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/io/format_text.h"
#include "seqmatchnet/data/route/route_text.h"
#include "seqmatchnet/data/route/utm.h"

namespace seqmatchnet {

namespace {

const char* kIsoExample = "2021-03-05T10:20:30.5Z";

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

// The header's columns: name -> field index.
class CsvHeader {
 public:
  CsvHeader(const std::string& path, const std::vector<std::string>& names) : width_(names.size()) {
    for (size_t i = 0; i < names.size(); ++i) {
      const std::string name = lower(names[i]);
      if (name.empty()) continue;
      if (!index_.emplace(name, i).second) throw UserError(path + ": header names column '" + name + "' twice");
    }
  }
  std::optional<size_t> find(const std::string& name) const {
    const auto it = index_.find(name);
    if (it == index_.end()) return std::nullopt;
    return it->second;
  }
  size_t width() const { return width_; }

 private:
  std::map<std::string, size_t> index_;
  size_t width_;
};

double number_field(const std::vector<std::string>& fields, size_t column, const char* name, const std::string& where) {
  double v = 0;
  if (!parse_number(fields[column], &v)) {
    throw UserError(where + ": " + name + " is '" + fields[column] + "', expected a number");
  }
  return v;
}

// A t value: seconds as a number, or an ISO 8601 time (seconds since the epoch).
double time_field(const std::string& text, const std::string& where) {
  double t = 0;
  if (parse_number(text, &t) || parse_iso8601_seconds(text, &t)) return t;
  throw UserError(where + ": t is '" + text + "', expected a number of seconds or an ISO 8601 time like " + kIsoExample);
}

}  // namespace

double parse_iso8601(const std::string& text, const std::string& what) {
  double seconds = 0;
  if (!parse_iso8601_seconds(text, &seconds)) {
    throw UserError(what + " is '" + text + "', expected an ISO 8601 time like " + kIsoExample);
  }
  return seconds;
}

GpsTrack read_csv_track(const std::string& path, int utm_zone) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw UserError(path + ": file not found");
  if (std::filesystem::is_directory(path, ec)) throw UserError(path + ": is a folder, expected a CSV file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UserError(path + ": cannot read: " + std::strerror(errno));

  GpsTrack track;
  track.source = path;
  std::optional<CsvHeader> header;
  std::optional<size_t> lat, lon, x, y, t, image;
  std::optional<UtmProjector> projector;
  std::string previous_t_text;
  std::string line;
  for (int64_t number = 1; std::getline(in, line); ++number) {
    if (number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte order mark
    const std::string text = trimmed(line);
    if (text.empty() || text[0] == '#') continue;
    const std::vector<std::string> fields = split_fields(text, ',');
    if (!header) {
      header.emplace(path, fields);
      lat = header->find("lat"), lon = header->find("lon"), x = header->find("x"), y = header->find("y");
      t = header->find("t"), image = header->find("image");
      const bool geographic = lat && lon, metric = x && y;
      if (!geographic && !metric) throw UserError(path + ": header has no 'lat' and 'lon' (or 'x' and 'y') columns");
      if (geographic && metric) {
        throw UserError(path + ": header has both 'lat'/'lon' and 'x'/'y' columns (expected one kind of position)");
      }
      track.projected = geographic;
      track.has_times = t.has_value();
      track.has_images = image.has_value();
      if (geographic) projector.emplace(utm_zone);
      continue;
    }
    const std::string where = path + ": line " + std::to_string(number);
    if (fields.size() < header->width()) {
      throw UserError(where + " has " + std::to_string(fields.size()) + " fields, expected " +
                      std::to_string(header->width()) + " like the header");
    }
    GpsFix fix;
    if (track.projected) {
      const double la = number_field(fields, *lat, "lat", where), lo = number_field(fields, *lon, "lon", where);
      const UtmPosition p = projector->project(la, lo, where);
      fix.easting = p.easting;
      fix.northing = p.northing;
    } else {
      fix.easting = number_field(fields, *x, "x", where);
      fix.northing = number_field(fields, *y, "y", where);
    }
    if (t) {
      const std::string& t_text = fields[*t];
      fix.t = time_field(t_text, where);
      if (!track.fixes.empty() && fix.t < track.fixes.back().t) {
        throw UserError(where + ": t " + t_text + " is before the previous fix's " + previous_t_text +
                        " (expected times in increasing order)");
      }
      previous_t_text = t_text;
    }
    if (image) fix.image = fields[*image];
    track.fixes.push_back(std::move(fix));
  }
  if (in.bad()) throw UserError(path + ": cannot read: " + std::strerror(errno));
  if (track.fixes.empty()) throw UserError(path + ": no fixes (expected a header and at least one row)");
  if (projector) {
    track.zone = projector->zone();
    track.north = projector->north();
  }
  return track;
}

}  // namespace seqmatchnet
