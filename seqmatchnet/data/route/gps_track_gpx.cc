// read_gpx_track (gps_track.h): a GPX file's track points, through pugixml.
#include <pugixml.hpp>

#include <filesystem>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/route/gps_track.h"
#include "seqmatchnet/data/route/route_text.h"
#include "seqmatchnet/data/route/utm.h"

namespace seqmatchnet {

namespace {

double coordinate(const pugi::xml_node& point, const char* name, const std::string& where) {
  const pugi::xml_attribute attribute = point.attribute(name);
  if (!attribute) throw UserError(where + " has no " + name + " attribute");
  const std::string text = trimmed(attribute.value());
  double v = 0;
  if (!parse_number(text, &v)) throw UserError(where + ": " + name + " is '" + text + "', expected a number");
  return v;
}

}  // namespace

GpsTrack read_gpx_track(const std::string& path, int utm_zone) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw UserError(path + ": file not found");
  if (std::filesystem::is_directory(path, ec)) throw UserError(path + ": is a folder, expected a GPX file");
  pugi::xml_document document;
  const pugi::xml_parse_result parsed = document.load_file(path.c_str());
  if (parsed.status == pugi::status_file_not_found || parsed.status == pugi::status_io_error) {
    throw UserError(path + ": cannot read: " + parsed.description());
  }
  if (!parsed) {
    throw UserError(path + ": not XML: " + parsed.description() + " at byte " + std::to_string(parsed.offset));
  }
  const pugi::xml_node gpx = document.document_element();
  if (std::string(gpx.name()) != "gpx") {
    throw UserError(path + ": not a GPX file (expected a <gpx> root element, found <" + gpx.name() + ">)");
  }

  GpsTrack track;
  track.source = path;
  track.projected = true;
  track.has_times = true;
  UtmProjector projector(utm_zone);
  std::string previous_time;
  int64_t number = 0;
  for (const pugi::xml_node& trk : gpx.children("trk")) {
    for (const pugi::xml_node& segment : trk.children("trkseg")) {
      for (const pugi::xml_node& point : segment.children("trkpt")) {
        const std::string where = path + ": trkpt " + std::to_string(++number);
        const double lat = coordinate(point, "lat", where), lon = coordinate(point, "lon", where);
        const pugi::xml_node time = point.child("time");
        if (!time) throw UserError(where + " has no <time> (a GPX track is matched to frames by time)");
        const std::string time_text = trimmed(time.child_value());
        GpsFix fix;
        fix.t = parse_iso8601(time_text, where + ": time");
        if (!track.fixes.empty() && fix.t < track.fixes.back().t) {
          throw UserError(where + ": time " + time_text + " is before the previous trkpt's " + previous_time +
                          " (expected times in increasing order)");
        }
        previous_time = time_text;
        const UtmPosition p = projector.project(lat, lon, where);
        fix.easting = p.easting;
        fix.northing = p.northing;
        track.fixes.push_back(std::move(fix));
      }
    }
  }
  if (track.fixes.empty()) throw UserError(path + ": no trkpt (expected track points in gpx/trk/trkseg/trkpt)");
  track.zone = projector.zone();
  track.north = projector.north();
  return track;
}

}  // namespace seqmatchnet
