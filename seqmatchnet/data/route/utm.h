#pragma once
// Latitude and longitude (WGS84 degrees) to UTM metres, through GeographicLib, so that a camera
// log's GPS fixes become the easting / northing positions the rest of seqmatchnet measures
// distances in (the authors' MSLS and Oxford files hold UTM metres too).
//
//   UtmPosition p = to_utm(33.3, 44.4);     // zone 38, north, easting 444140.54, northing 3684706.36
//   UtmProjector projector(0);               // a traversal: every fix in the first fix's zone
//   UtmPosition q = projector.project(lat, lon, "drive.csv: line 5");
//
// Only UTM zones 1-60 are used, never the polar UPS system (zone 0 of GeographicLib): beyond
// 84 N / 80 S the projection grows too large and GeographicLib's range check refuses the point.

#include <string>

namespace seqmatchnet {

struct UtmPosition {
  double easting = 0;   // metres, 500000 on the zone's central meridian
  double northing = 0;  // metres from the equator; in the south, 10000000 minus the distance
  int zone = 0;         // 1-60
  bool north = true;    // hemisphere: true north, false south
};

// The UTM position of (lat, lon) in degrees. zone 0: the point's own standard zone (with the
// Norway and Svalbard exceptions); 1-60: that zone, forced, as a traversal projects all its fixes
// into one zone even where the route crosses a zone boundary.
// Throws UserError with one line (no file: callers prefix it):
//   "latitude 95 is outside [-90, 90] degrees", "longitude -181 is outside [-180, 180] degrees",
//   "UTM zone 61 is outside 1-60",
//   "cannot project latitude 10, longitude 100 into UTM zone 31: <GeographicLib's reason>"
//   (a forced zone too far from the point, or a polar latitude).
UtmPosition to_utm(double lat, double lon, int zone = 0);

// The inverse of to_utm: latitude and longitude (WGS84 degrees) of `p`, in its zone and
// hemisphere (a map's matched place as a GPS fix). UserError "UTM zone 0 is outside 1-60" for an
// unprojected position, or GeographicLib's reason for one too far outside its zone.
struct LatLon {
  double lat = 0;
  double lon = 0;
};
LatLon from_utm(const UtmPosition& p);

// Projects the fixes of one traversal into one zone and hemisphere: the zone given, or, when it
// is 0, the first fix's standard zone. A later fix in the other hemisphere is refused rather
// than given a northing that jumps by 10000 km.
class UtmProjector {
 public:
  // zone: 0 (the first fix's) or 1-60. UserError "UTM zone 61 is outside 1-60 (0 = the first
  // fix's zone)" otherwise.
  explicit UtmProjector(int zone);

  // to_utm(lat, lon, zone) for the traversal's zone. `where` starts every error message
  // ("drive.csv: line 5"), which is then to_utm's, or "<where>: latitude -0.5 is in the southern
  // hemisphere, the first fix in the northern (a traversal is projected into one UTM zone and
  // hemisphere)".
  UtmPosition project(double lat, double lon, const std::string& where);

  // The zone and hemisphere in use: the forced zone (north until a fix says otherwise), or the
  // first fix's; 0 before the first fix when none was forced.
  int zone() const { return zone_; }
  bool north() const { return north_; }

 private:
  int zone_ = 0;
  bool north_ = true;
  bool have_fix_ = false;
};

}  // namespace seqmatchnet
