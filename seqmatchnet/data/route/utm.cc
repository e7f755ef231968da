#include "seqmatchnet/data/route/utm.h"

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/UTMUPS.hpp>

#include <algorithm>
#include <cmath>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/io/format_text.h"

namespace seqmatchnet {

namespace {

void check_zone(int zone, const std::string& note) {
  if (zone < 0 || zone > GeographicLib::UTMUPS::MAXUTMZONE) {
    throw UserError("UTM zone " + std::to_string(zone) + " is outside 1-60" + note);
  }
}

// GeographicLib's messages are one line; a newline would still break ours.
std::string one_line(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

}  // namespace

UtmPosition to_utm(double lat, double lon, int zone) {
  // NaN fails both comparisons, so it is refused here too.
  if (!(lat >= -90 && lat <= 90)) throw UserError("latitude " + number_text(lat) + " is outside [-90, 90] degrees");
  if (!(lon >= -180 && lon <= 180)) throw UserError("longitude " + number_text(lon) + " is outside [-180, 180] degrees");
  check_zone(zone, "");
  // UTM (not STANDARD) for zone 0: the standard UTM zone even near the poles, where STANDARD
  // would pick UPS and a zone number of 0 that our positions use for "not projected".
  const int setzone = zone == 0 ? static_cast<int>(GeographicLib::UTMUPS::UTM) : zone;
  UtmPosition p;
  try {
    GeographicLib::UTMUPS::Forward(lat, lon, p.zone, p.north, p.easting, p.northing, setzone);
  } catch (const GeographicLib::GeographicErr& e) {
    const std::string into = zone == 0 ? "UTM" : "UTM zone " + std::to_string(zone);
    throw UserError("cannot project latitude " + number_text(lat) + ", longitude " + number_text(lon) + " into " +
                    into + ": " + one_line(e.what()));
  }
  return p;
}

LatLon from_utm(const UtmPosition& p) {
  if (p.zone < 1) throw UserError("UTM zone " + std::to_string(p.zone) + " is outside 1-60");
  check_zone(p.zone, "");
  LatLon out;
  try {
    GeographicLib::UTMUPS::Reverse(p.zone, p.north, p.easting, p.northing, out.lat, out.lon);
  } catch (const GeographicLib::GeographicErr& e) {
    throw UserError("cannot unproject easting " + number_text(p.easting) + ", northing " + number_text(p.northing) +
                    " of UTM zone " + std::to_string(p.zone) + ": " + one_line(e.what()));
  }
  return out;
}

UtmProjector::UtmProjector(int zone) : zone_(zone) { check_zone(zone, " (0 = the first fix's zone)"); }

UtmPosition UtmProjector::project(double lat, double lon, const std::string& where) {
  UtmPosition p;
  try {
    p = to_utm(lat, lon, zone_);
  } catch (const UserError& e) {
    throw UserError(where + ": " + e.what());
  }
  if (!have_fix_) {
    zone_ = p.zone;
    north_ = p.north;
    have_fix_ = true;
  } else if (p.north != north_) {
    const auto side = [](bool north) { return north ? std::string("northern") : std::string("southern"); };
    throw UserError(where + ": latitude " + number_text(lat) + " is in the " + side(p.north) +
                    " hemisphere, the first fix in the " + side(north_) +
                    " (a traversal is projected into one UTM zone and hemisphere)");
  }
  return p;
}

}  // namespace seqmatchnet
