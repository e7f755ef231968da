#pragma once
// Where a camera was, and when: the GPS track of one traversal, read from a CSV file, a GPX file
// or the images' own EXIF, as easting / northing metres in one UTM zone (utm.h).
//
//   GpsTrack track = read_csv_track("drive1.csv", 0);      // lat,lon[,t][,image]  or  x,y[,...]
//   GpsTrack track = read_gpx_track("drive1.gpx", 0);      // gpx/trk/trkseg/trkpt with <time>
//   GpsTrack track = read_exif_track(jpeg_files, 0);       // GPSLatitude / GPSLongitude per image
//
// A track only says where the fixes are; route_builder.h gives each camera frame its position
// from it, by image name or by time. utm_zone, in every reader: 0 = the zone of the first fix,
// 1-60 = that zone for every fix (two traversals of one route must share a zone).
//
// Every error caused by a file is a UserError with one line naming it and, for CSV, the line
// (1-based, counting every line of the file), for GPX, the trkpt (1-based, in document order).

#include <limits>
#include <string>
#include <vector>

namespace seqmatchnet {

struct GpsFix {
  double t = std::numeric_limits<double>::quiet_NaN();  // seconds (since the Unix epoch for ISO 8601 times); NaN if unknown
  double easting = 0;   // metres (UTM, or the file's own x when not projected)
  double northing = 0;  // metres (UTM, or the file's own y)
  std::string image;    // the image file's name this fix belongs to; "" if none
};

struct GpsTrack {
  std::string source;            // the file read, or "EXIF of N images in DIR", for messages
  std::vector<GpsFix> fixes;     // in the file's order; in time order when has_times
  bool has_times = false;        // every fix has a time (CSV: a t column; GPX: always)
  bool has_images = false;       // the fixes carry image names (CSV: an image column; EXIF: always)
  bool projected = false;        // positions came from latitude / longitude (false: the file's x, y metres)
  int zone = 0;                  // UTM zone 1-60 when projected, 0 otherwise
  bool north = true;             // hemisphere when projected (meaningless otherwise)
};

// A CSV track. The first line that is neither blank nor a `#` comment is a header naming the
// columns (case-insensitive, any order, extra columns ignored, values trimmed of surrounding
// whitespace; no quoting, so no commas inside values):
//   lat, lon   degrees (WGS84), projected to UTM in utm_zone   } exactly one of the two pairs
//   x, y       metres, used as they are (zone 0)               }
//   t          optional: seconds as a number, or an ISO 8601 time (parse_iso8601), in
//              non-decreasing order
//   image      optional: the name of the image file taken at this fix ("" = a fix without image)
// Blank lines and lines starting with # are skipped everywhere. UserError, e.g.:
//   "f.csv: file not found" / "f.csv: cannot read: <reason>"
//   "f.csv: header has no 'lat' and 'lon' (or 'x' and 'y') columns"
//   "f.csv: header has both 'lat'/'lon' and 'x'/'y' columns (expected one kind of position)"
//   "f.csv: header names column 't' twice"
//   "f.csv: line 4 has 2 fields, expected 4 like the header"
//   "f.csv: line 5: lat is 'abc', expected a number"
//   "f.csv: line 5: latitude 95 is outside [-90, 90] degrees"
//   "f.csv: line 7: t 12 is before the previous fix's 13 (expected times in increasing order)"
//   "f.csv: line 8: t is '2021-13-05T10:20:30Z', expected a number of seconds or an ISO 8601 time like 2021-03-05T10:20:30.5Z"
//   "f.csv: no fixes (expected a header and at least one row)"
GpsTrack read_csv_track(const std::string& path, int utm_zone);

// A GPX 1.0 / 1.1 track: every gpx/trk/trkseg/trkpt, in document order (segments and tracks one
// after the other), with its lat and lon attributes and its <time> child. Waypoints and routes
// (wpt, rte) are ignored. UserError, e.g.:
//   "f.gpx: not XML: <pugixml's description> at byte 120"
//   "f.gpx: not a GPX file (expected a <gpx> root element, found <kml>)"
//   "f.gpx: no trkpt (expected track points in gpx/trk/trkseg/trkpt)"
//   "f.gpx: trkpt 3 has no lat attribute" / "f.gpx: trkpt 3: lon is 'abc', expected a number"
//   "f.gpx: trkpt 3 has no <time> (a GPX track is matched to frames by time)"
//   "f.gpx: trkpt 4: time 2021-03-05T10:20:29Z is before the previous trkpt's 2021-03-05T10:20:30Z (expected times in increasing order)"
//   "f.gpx: trkpt 3: latitude 95 is outside [-90, 90] degrees"
GpsTrack read_gpx_track(const std::string& path, int utm_zone);

// The positions in the images' EXIF, one fix per image in the order given: GPSLatitude and
// GPSLongitude (degrees, minutes, seconds as three rationals) with GPSLatitudeRef /
// GPSLongitudeRef (S and W negative); the time from DateTimeOriginal ("YYYY:MM:DD HH:MM:SS",
// UTC unless OffsetTimeOriginal gives the offset) plus SubSecTimeOriginal when present. The
// fix's image is the file's name without its folder. has_times only when every image has a
// time ("0000:00:00 00:00:00", which cameras write for "unknown", counts as none).
// UserError, e.g.:
//   "img.jpg: file not found" / "img.jpg: cannot read its metadata: <exiv2's reason>"
//   "img.jpg: no EXIF GPS position (expected GPSLatitude and GPSLongitude when positions come from the images' EXIF)"
//   "img.jpg: EXIF GPSLatitude has 2 values, expected 3 (degrees, minutes, seconds)"
//   "img.jpg: EXIF GPSLatitudeRef is 'X', expected N or S"
//   "img.jpg: EXIF DateTimeOriginal is '2021:13:05 10:20:30', expected YYYY:MM:DD HH:MM:SS"
//   "no images to read EXIF positions from"
GpsTrack read_exif_track(const std::vector<std::string>& image_files, int utm_zone);

// Seconds since the Unix epoch (UTC) of an ISO 8601 date and time:
//   2021-03-05T10:20:30Z, 2021-03-05T10:20:30.25Z, 2021-03-05T11:20:30+01:00 (or +0100, +01),
//   2021-03-05T10:20:30 (no zone: UTC); a space may stand for the T, z for the Z.
// Fields are range-checked (month 1-12, the month's days, hour 0-23, minute 0-59, second 0-60).
// `what` names the value for the error: UserError("<what> is '<text>', expected an ISO 8601 time
// like 2021-03-05T10:20:30.5Z").
double parse_iso8601(const std::string& text, const std::string& what);

}  // namespace seqmatchnet
