// GPS tracks (data/route/gps_track.h): CSV with latitude / longitude or x, y metres, GPX written
// here, the EXIF of a JPEG written with OpenCV and tagged with exiv2, ISO 8601 times, and every
// bad input's one-line error.

#include "seqmatchnet/data/route/gps_track.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <exiv2/exiv2.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "seqmatchnet/data/route/utm.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

using test::contains;
using test::error_of;

class RouteTrackTest : public test::TempFolderTest {
 protected:
  RouteTrackTest() : TempFolderTest("seqmatchnet_route_track_") {}

  // A small JPEG, with the EXIF tags given as (key, value text) pairs.
  std::string write_jpeg(const std::string& name, const std::vector<std::pair<std::string, std::string>>& tags) {
    const std::string file = path(name);
    cv::Mat pixels(8, 8, CV_8UC3, cv::Scalar(10, 120, 200));
    EXPECT_TRUE(cv::imwrite(file, pixels));
    auto image = Exiv2::ImageFactory::open(file);
    image->readMetadata();
    Exiv2::ExifData exif;
    for (const auto& [key, value] : tags) exif[key] = value;  // parsed by the tag's type (rationals "48/1 51/1 3024/100")
    image->setExifData(exif);
    image->writeMetadata();
    return file;
  }
};

void expect_at(const GpsFix& fix, double lat, double lon, int zone) {
  const UtmPosition p = to_utm(lat, lon, zone);
  EXPECT_NEAR(fix.easting, p.easting, 0.01);
  EXPECT_NEAR(fix.northing, p.northing, 0.01);
}

TEST(RouteIso8601, FormsAndOffsets) {
  EXPECT_EQ(parse_iso8601("2021-03-05T10:20:30Z", "t"), 1614939630.0);
  EXPECT_EQ(parse_iso8601("2021-03-05T10:20:30.5Z", "t"), 1614939630.5);
  EXPECT_EQ(parse_iso8601("2021-03-05T11:20:30+01:00", "t"), 1614939630.0);
  EXPECT_EQ(parse_iso8601("2021-03-05T09:20:30-0100", "t"), 1614939630.0);
  EXPECT_EQ(parse_iso8601("2021-03-05T12:20:30+02", "t"), 1614939630.0);
  EXPECT_EQ(parse_iso8601("2021-03-05 10:20:30", "t"), 1614939630.0);  // no zone: UTC
  EXPECT_EQ(parse_iso8601("2024-02-29T23:59:59Z", "t"), 1709251199.0);  // a leap day
  EXPECT_EQ(parse_iso8601("1969-12-31T23:00:00Z", "t"), -3600.0);
  EXPECT_EQ(error_of([] { parse_iso8601("2023-02-29T10:00:00Z", "f.gpx: trkpt 2: time"); }),
            "f.gpx: trkpt 2: time is '2023-02-29T10:00:00Z', expected an ISO 8601 time like 2021-03-05T10:20:30.5Z");
  for (const char* bad : {"2021-03-05", "2021-3-05T10:20:30Z", "2021-03-05T24:00:00Z", "2021-03-05T10:20:30Q",
                          "2021-03-05T10:20:30.Z", "2021-03-05T10:20:30+1"}) {
    EXPECT_TRUE(contains(error_of([&] { parse_iso8601(bad, "t"); }), "expected an ISO 8601 time")) << bad;
  }
}

TEST_F(RouteTrackTest, CsvWithLatLonTimesAndImages) {
  const std::string f = write_file("drive.csv",
                                   "# a drive through Paris\n"
                                   "\n"
                                   "t, Lat, lon ,image,speed\n"
                                   "2021-03-05T10:20:30Z, 48.8584, 2.2945, a.jpg, 3\n"
                                   "# a comment between rows\n"
                                   "2021-03-05T11:20:31+01:00,48.8585,2.2946,b.jpg,3\r\n"
                                   "1614939632.5,48.8586,2.2947,,3\n");
  const GpsTrack track = read_csv_track(f, 0);
  EXPECT_EQ(track.source, f);
  ASSERT_EQ(track.fixes.size(), 3u);
  EXPECT_TRUE(track.projected);
  EXPECT_TRUE(track.has_times);
  EXPECT_TRUE(track.has_images);
  EXPECT_EQ(track.zone, 31);
  EXPECT_TRUE(track.north);
  EXPECT_EQ(track.fixes[0].t, 1614939630.0);
  EXPECT_EQ(track.fixes[1].t, 1614939631.0);
  EXPECT_EQ(track.fixes[2].t, 1614939632.5);
  EXPECT_EQ(track.fixes[0].image, "a.jpg");
  EXPECT_EQ(track.fixes[2].image, "");
  expect_at(track.fixes[0], 48.8584, 2.2945, 0);
  expect_at(track.fixes[2], 48.8586, 2.2947, 0);

  // A forced zone: every fix in it.
  const GpsTrack forced = read_csv_track(f, 30);
  EXPECT_EQ(forced.zone, 30);
  expect_at(forced.fixes[1], 48.8585, 2.2946, 30);
}

TEST_F(RouteTrackTest, CsvWithMetresIsUsedAsItIs) {
  const std::string f = write_file("xy.csv", "y,x\n10,0.5\n-3.25,1e3\n");
  const GpsTrack track = read_csv_track(f, 0);
  EXPECT_FALSE(track.projected);
  EXPECT_FALSE(track.has_times);
  EXPECT_FALSE(track.has_images);
  EXPECT_EQ(track.zone, 0);
  ASSERT_EQ(track.fixes.size(), 2u);
  EXPECT_EQ(track.fixes[0].easting, 0.5);
  EXPECT_EQ(track.fixes[0].northing, 10.0);
  EXPECT_EQ(track.fixes[1].easting, 1000.0);
  EXPECT_EQ(track.fixes[1].northing, -3.25);
  EXPECT_TRUE(std::isnan(track.fixes[0].t));
}

TEST_F(RouteTrackTest, CsvErrorsNameFileAndLine) {
  const auto error = [&](const std::string& text) {
    const std::string f = write_file("bad.csv", text);
    return error_of([&] { read_csv_track(f, 0); });
  };
  const std::string f = path("bad.csv");
  EXPECT_EQ(error_of([&] { read_csv_track(path("none.csv"), 0); }), path("none.csv") + ": file not found");
  EXPECT_EQ(error("t,lat,image\n1,2,a\n"), f + ": header has no 'lat' and 'lon' (or 'x' and 'y') columns");
  EXPECT_EQ(error("lat,lon,x,y\n"), f + ": header has both 'lat'/'lon' and 'x'/'y' columns (expected one kind of position)");
  EXPECT_EQ(error("lat,lon,t,T\n"), f + ": header names column 't' twice");
  EXPECT_EQ(error("lat,lon,t\n1,2,3\n\n1,2\n"), f + ": line 4 has 2 fields, expected 3 like the header");
  EXPECT_EQ(error("t,lat,lon\n1,1,2\n2,1,2\n3,1,2\n4,abc,2\n"), f + ": line 5: lat is 'abc', expected a number");
  EXPECT_EQ(error("lat,lon\n1,\n"), f + ": line 2: lon is '', expected a number");
  EXPECT_EQ(error("x,y\n1,nan\n"), f + ": line 2: y is 'nan', expected a number");
  EXPECT_EQ(error("lat,lon\n48,2\n95,2\n"), f + ": line 3: latitude 95 is outside [-90, 90] degrees");
  EXPECT_EQ(error("lat,lon\n48,2\n48,-200\n"), f + ": line 3: longitude -200 is outside [-180, 180] degrees");
  EXPECT_EQ(error("x,y,t\n0,0,10\n0,0,11\n0,0,12\n0,0,13\n0,0,13\n0,0,12\n"),
            f + ": line 7: t 12 is before the previous fix's 13 (expected times in increasing order)");
  EXPECT_EQ(error("x,y,t\n0,0,2021-03-05T10:20:30Z\n0,0,2021-03-05T10:20:29Z\n"),
            f + ": line 3: t 2021-03-05T10:20:29Z is before the previous fix's 2021-03-05T10:20:30Z (expected times in "
                "increasing order)");
  EXPECT_EQ(error("x,y,t\n0,0,2021-13-05T10:20:30Z\n"),
            f + ": line 2: t is '2021-13-05T10:20:30Z', expected a number of seconds or an ISO 8601 time like "
                "2021-03-05T10:20:30.5Z");
  EXPECT_EQ(error("# only a comment\nlat,lon\n\n"), f + ": no fixes (expected a header and at least one row)");
  EXPECT_EQ(error(""), f + ": no fixes (expected a header and at least one row)");
}

std::string gpx(const std::string& body) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<gpx version=\"1.1\" creator=\"test\" xmlns=\"http://www.topografix.com/GPX/1/1\">\n" +
         body + "</gpx>\n";
}

std::string trkpt(const std::string& attributes, const std::string& time) {
  return "<trkpt " + attributes + "><ele>35</ele>" + (time.empty() ? "" : "<time>" + time + "</time>") + "</trkpt>\n";
}

TEST_F(RouteTrackTest, GpxTrackPointsOfAllSegmentsInOrder) {
  const std::string f = write_file(
      "drive.gpx", gpx("<wpt lat=\"1\" lon=\"1\"><time>2000-01-01T00:00:00Z</time></wpt>\n"
                       "<trk><name>drive</name>\n<trkseg>\n" +
                       trkpt("lat=\"-33.8688\" lon=\"151.2093\"", "2021-03-05T10:20:30Z") +
                       trkpt("lon=\"151.2094\" lat=\"-33.8689\"", "2021-03-05T10:20:31.5Z") +
                       "</trkseg>\n<trkseg>\n" + trkpt("lat=\"-33.8690\" lon=\"151.2095\"", " 2021-03-05T21:20:40+11:00 ") +
                       "</trkseg>\n</trk>\n"));
  const GpsTrack track = read_gpx_track(f, 0);
  ASSERT_EQ(track.fixes.size(), 3u);
  EXPECT_TRUE(track.projected);
  EXPECT_TRUE(track.has_times);
  EXPECT_FALSE(track.has_images);
  EXPECT_EQ(track.zone, 56);
  EXPECT_FALSE(track.north);
  EXPECT_EQ(track.fixes[0].t, 1614939630.0);
  EXPECT_EQ(track.fixes[1].t, 1614939631.5);
  EXPECT_EQ(track.fixes[2].t, 1614939640.0);
  expect_at(track.fixes[0], -33.8688, 151.2093, 0);
  expect_at(track.fixes[1], -33.8689, 151.2094, 0);
  expect_at(track.fixes[2], -33.8690, 151.2095, 0);
}

TEST_F(RouteTrackTest, GpxErrorsNameFileAndTrackPoint) {
  const std::string f = path("bad.gpx");
  const auto error = [&](const std::string& text) {
    write_file("bad.gpx", text);
    return error_of([&] { read_gpx_track(f, 0); });
  };
  const std::string ok1 = trkpt("lat=\"48\" lon=\"2\"", "2021-03-05T10:20:30Z");
  const std::string ok2 = trkpt("lat=\"48\" lon=\"2\"", "2021-03-05T10:20:31Z");
  const auto track = [](const std::string& points) { return gpx("<trk><trkseg>" + points + "</trkseg></trk>"); };
  EXPECT_EQ(error_of([&] { read_gpx_track(path("none.gpx"), 0); }), path("none.gpx") + ": file not found");
  EXPECT_TRUE(contains(error("lat,lon\n48,2\n"), f + ": not XML: "));
  EXPECT_TRUE(contains(error("<gpx><trk>"), f + ": not XML: "));
  EXPECT_EQ(error("<kml><Placemark/></kml>"), f + ": not a GPX file (expected a <gpx> root element, found <kml>)");
  EXPECT_EQ(error(gpx("<trk><trkseg></trkseg></trk>")), f + ": no trkpt (expected track points in gpx/trk/trkseg/trkpt)");
  EXPECT_EQ(error(track(ok1 + ok2 + trkpt("lon=\"2\"", "2021-03-05T10:20:32Z"))), f + ": trkpt 3 has no lat attribute");
  EXPECT_EQ(error(track(ok1 + trkpt("lat=\"48\" lon=\"abc\"", "2021-03-05T10:20:32Z"))),
            f + ": trkpt 2: lon is 'abc', expected a number");
  EXPECT_EQ(error(track(ok1 + ok2 + trkpt("lat=\"48\" lon=\"2\"", ""))),
            f + ": trkpt 3 has no <time> (a GPX track is matched to frames by time)");
  EXPECT_EQ(error(track(ok1 + trkpt("lat=\"48\" lon=\"2\"", "yesterday"))),
            f + ": trkpt 2: time is 'yesterday', expected an ISO 8601 time like 2021-03-05T10:20:30.5Z");
  EXPECT_EQ(error(track(ok2 + ok1)), f + ": trkpt 2: time 2021-03-05T10:20:30Z is before the previous trkpt's "
                                         "2021-03-05T10:20:31Z (expected times in increasing order)");
  EXPECT_EQ(error(track(ok1 + trkpt("lat=\"95\" lon=\"2\"", "2021-03-05T10:20:32Z"))),
            f + ": trkpt 2: latitude 95 is outside [-90, 90] degrees");
}

TEST_F(RouteTrackTest, ExifPositionsAndTimes) {
  // 48 51' 30.24" N, 2 17' 40.2" W (a western longitude, so negative); 33 52' 7.68" S, 151 12' 33.48" E.
  const std::string a = write_jpeg("a.jpg", {{"Exif.GPSInfo.GPSLatitude", "48/1 51/1 3024/100"},
                                             {"Exif.GPSInfo.GPSLatitudeRef", "N"},
                                             {"Exif.GPSInfo.GPSLongitude", "2/1 17/1 402/10"},
                                             {"Exif.GPSInfo.GPSLongitudeRef", "W"},
                                             {"Exif.Photo.DateTimeOriginal", "2021:03:05 10:20:30"},
                                             {"Exif.Photo.SubSecTimeOriginal", "25"}});
  const std::string b = write_jpeg("b.jpg", {{"Exif.GPSInfo.GPSLatitude", "48/1 51/1 3100/100"},
                                             {"Exif.GPSInfo.GPSLatitudeRef", "N"},
                                             {"Exif.GPSInfo.GPSLongitude", "2/1 17/1 41/1"},
                                             {"Exif.GPSInfo.GPSLongitudeRef", "W"},
                                             {"Exif.Photo.DateTimeOriginal", "2021:03:05 11:20:31"},
                                             {"Exif.Photo.OffsetTimeOriginal", "+01:00"}});
  const GpsTrack track = read_exif_track({a, b}, 0);
  ASSERT_EQ(track.fixes.size(), 2u);
  EXPECT_TRUE(track.projected);
  EXPECT_TRUE(track.has_images);
  EXPECT_TRUE(track.has_times);
  EXPECT_EQ(track.zone, 30);
  EXPECT_TRUE(track.north);
  EXPECT_EQ(track.source, "EXIF of 2 images in " + dir().string());
  EXPECT_EQ(track.fixes[0].image, "a.jpg");
  EXPECT_EQ(track.fixes[1].image, "b.jpg");
  expect_at(track.fixes[0], 48 + 51 / 60.0 + 30.24 / 3600, -(2 + 17 / 60.0 + 40.2 / 3600), 30);
  expect_at(track.fixes[1], 48 + 51 / 60.0 + 31.0 / 3600, -(2 + 17 / 60.0 + 41.0 / 3600), 30);
  EXPECT_EQ(track.fixes[0].t, 1614939630.25);
  EXPECT_EQ(track.fixes[1].t, 1614939631.0);

  // Without a time in one image: the track has no times, the other image keeps its own.
  const std::string c = write_jpeg("c.jpg", {{"Exif.GPSInfo.GPSLatitude", "33/1 52/1 768/100"},
                                             {"Exif.GPSInfo.GPSLatitudeRef", "S"},
                                             {"Exif.GPSInfo.GPSLongitude", "151/1 12/1 3348/100"},
                                             {"Exif.GPSInfo.GPSLongitudeRef", "E"},
                                             {"Exif.Photo.DateTimeOriginal", "0000:00:00 00:00:00"}});
  const GpsTrack south = read_exif_track({c}, 0);
  EXPECT_FALSE(south.has_times);
  EXPECT_TRUE(std::isnan(south.fixes[0].t));
  EXPECT_EQ(south.zone, 56);
  EXPECT_FALSE(south.north);
  expect_at(south.fixes[0], -(33 + 52 / 60.0 + 7.68 / 3600), 151 + 12 / 60.0 + 33.48 / 3600, 56);
}

TEST_F(RouteTrackTest, ExifErrorsNameTheImage) {
  const std::string plain = write_jpeg("plain.jpg", {{"Exif.Photo.DateTimeOriginal", "2021:03:05 10:20:30"}});
  EXPECT_EQ(error_of([&] { read_exif_track({plain}, 0); }),
            plain + ": no EXIF GPS position (expected GPSLatitude and GPSLongitude when positions come from the images' EXIF)");
  const std::string text = write_file("text.jpg", "not an image at all\n");
  EXPECT_TRUE(contains(error_of([&] { read_exif_track({text}, 0); }), text + ": cannot read its metadata: "));
  EXPECT_EQ(error_of([&] { read_exif_track({path("none.jpg")}, 0); }), path("none.jpg") + ": file not found");
  EXPECT_EQ(error_of([&] { read_exif_track({}, 0); }), "no images to read EXIF positions from");
  const std::vector<std::pair<std::string, std::string>> position = {{"Exif.GPSInfo.GPSLatitude", "48/1 51/1 0/1"},
                                                                     {"Exif.GPSInfo.GPSLongitude", "2/1 17/1 0/1"},
                                                                     {"Exif.GPSInfo.GPSLongitudeRef", "E"}};
  const std::string no_ref = write_jpeg("no_ref.jpg", position);
  EXPECT_EQ(error_of([&] { read_exif_track({no_ref}, 0); }),
            no_ref + ": EXIF GPSLatitude without GPSLatitudeRef (expected N or S)");
  std::vector<std::pair<std::string, std::string>> bad_time = position;
  bad_time.push_back({"Exif.GPSInfo.GPSLatitudeRef", "N"});
  bad_time.push_back({"Exif.Photo.DateTimeOriginal", "2021:13:05 10:20:30"});
  const std::string late = write_jpeg("bad_time.jpg", bad_time);
  EXPECT_EQ(error_of([&] { read_exif_track({late}, 0); }),
            late + ": EXIF DateTimeOriginal is '2021:13:05 10:20:30', expected YYYY:MM:DD HH:MM:SS");
  const std::string two = write_jpeg("two.jpg", {{"Exif.GPSInfo.GPSLatitude", "48/1 51/1"},
                                                 {"Exif.GPSInfo.GPSLatitudeRef", "N"},
                                                 {"Exif.GPSInfo.GPSLongitude", "2/1 17/1 0/1"},
                                                 {"Exif.GPSInfo.GPSLongitudeRef", "E"}});
  EXPECT_EQ(error_of([&] { read_exif_track({two}, 0); }),
            two + ": EXIF GPSLatitude has 2 values, expected 3 (degrees, minutes, seconds)");
}

}  // namespace
}  // namespace seqmatchnet
