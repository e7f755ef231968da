// Latitude / longitude to UTM (data/route/utm.h): textbook points, GeographicLib's documented
// example, the southern hemisphere, forced zones, the inverse and the one-line errors.

#include "seqmatchnet/data/route/utm.h"

#include <GeographicLib/UTMUPS.hpp>
#include <gtest/gtest.h>

#include <utility>

#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

using test::contains;
using test::error_of;

TEST(RouteUtm, CentralMeridianOnTheEquatorIsTheFalseEasting) {
  const UtmPosition p = to_utm(0, 3);  // zone 31 spans 0-6 E, its central meridian is 3 E
  EXPECT_EQ(p.zone, 31);
  EXPECT_TRUE(p.north);
  EXPECT_DOUBLE_EQ(p.easting, 500000.0);
  EXPECT_NEAR(p.northing, 0.0, 1e-3);
}

TEST(RouteUtm, EquatorAtZoneEdgeMatchesTheTextbookValue) {
  // 3 degrees west of zone 31's central meridian on the equator: easting 166021.443 m (WGS84).
  const UtmPosition p = to_utm(0, 0);
  EXPECT_EQ(p.zone, 31);
  EXPECT_TRUE(p.north);
  EXPECT_NEAR(p.easting, 166021.443, 1e-3);
  EXPECT_NEAR(p.northing, 0.0, 1e-3);
}

TEST(RouteUtm, GeographicLibsDocumentedExample) {
  // GeographicLib's UTMUPS example (examples/example-UTMUPS.cpp): 33.3 N, 44.4 E (Baghdad).
  const UtmPosition p = to_utm(33.3, 44.4);
  EXPECT_EQ(p.zone, 38);
  EXPECT_TRUE(p.north);
  EXPECT_NEAR(p.easting, 444140.54, 0.01);
  EXPECT_NEAR(p.northing, 3684706.36, 0.01);
}

TEST(RouteUtm, SouthernPointsCountNorthingFromTheFalseNorthing) {
  const UtmPosition p = to_utm(-33.8688, 151.2093);  // Sydney: zone 56 south
  EXPECT_EQ(p.zone, 56);
  EXPECT_FALSE(p.north);
  EXPECT_GT(p.northing, 6000000.0);  // 10000000 minus about 3750 km
  EXPECT_LT(p.northing, 10000000.0);
  // Just south of the equator: just below the false northing.
  const UtmPosition q = to_utm(-0.001, 3);
  EXPECT_FALSE(q.north);
  EXPECT_NEAR(q.northing, 10000000.0 - 110.53, 0.01);
}

TEST(RouteUtm, ForcedZoneProjectsIntoIt) {
  // 6.5 E lies in zone 32; forced into zone 31, it is 3.5 degrees east of that zone's central
  // meridian. The northings differ too (by 2877 m here: the grid's meridian convergence).
  const UtmPosition own = to_utm(50, 6.5), forced = to_utm(50, 6.5, 31);
  EXPECT_EQ(own.zone, 32);
  EXPECT_EQ(forced.zone, 31);
  EXPECT_LT(own.easting, 500000.0);
  EXPECT_GT(forced.easting, 500000.0 + 250000.0);
  // Both map back to the same point.
  for (const UtmPosition& p : {own, forced}) {
    double lat = 0, lon = 0;
    GeographicLib::UTMUPS::Reverse(p.zone, p.north, p.easting, p.northing, lat, lon);
    EXPECT_NEAR(lat, 50, 1e-9);
    EXPECT_NEAR(lon, 6.5, 1e-9);
  }
}

TEST(RouteUtm, ErrorsAreOneLine) {
  EXPECT_EQ(error_of([] { to_utm(95, 0); }), "latitude 95 is outside [-90, 90] degrees");
  EXPECT_EQ(error_of([] { to_utm(0, -181); }), "longitude -181 is outside [-180, 180] degrees");
  EXPECT_EQ(error_of([] { to_utm(0, 0, 61); }), "UTM zone 61 is outside 1-60");
  const std::string far = error_of([] { to_utm(10, 100, 31); });
  EXPECT_TRUE(contains(far, "cannot project latitude 10, longitude 100 into UTM zone 31: ")) << far;
  EXPECT_TRUE(contains(error_of([] { UtmProjector(-1); }), "UTM zone -1 is outside 1-60 (0 = the first fix's zone)"));
}

TEST(RouteUtm, ProjectorKeepsTheFirstFixsZoneAndHemisphere) {
  UtmProjector projector(0);
  const UtmPosition first = projector.project(50, 5.9, "t.csv: line 2");   // zone 31
  const UtmPosition second = projector.project(50, 6.1, "t.csv: line 3");  // zone 32 on its own
  EXPECT_EQ(first.zone, 31);
  EXPECT_EQ(second.zone, 31);
  EXPECT_EQ(projector.zone(), 31);
  EXPECT_NEAR(second.easting - first.easting, 14340, 30);  // 0.2 degrees of longitude at 50 N
  EXPECT_EQ(error_of([&] { projector.project(-1, 6, "t.csv: line 4"); }),
            "t.csv: line 4: latitude -1 is in the southern hemisphere, the first fix in the northern (a traversal is "
            "projected into one UTM zone and hemisphere)");
  EXPECT_EQ(error_of([&] { projector.project(95, 6, "t.csv: line 5"); }),
            "t.csv: line 5: latitude 95 is outside [-90, 90] degrees");
}

TEST(RouteUtm, FromUtmIsTheInverseInBothHemispheres) {
  for (const auto& [lat, lon] : {std::pair<double, double>{63.43, 10.40}, {-33.87, 151.21}, {0.5, -77.0}}) {
    const UtmPosition p = to_utm(lat, lon);
    const LatLon back = from_utm(p);
    EXPECT_NEAR(back.lat, lat, 1e-9) << lat << ", " << lon;
    EXPECT_NEAR(back.lon, lon, 1e-9) << lat << ", " << lon;
  }
  EXPECT_EQ(test::error_of([] { from_utm({500000, 0, 0, true}); }), "UTM zone 0 is outside 1-60");
}

}  // namespace
}  // namespace seqmatchnet
