// Traversal folders and the release files made from two of them (data/route/traversal_folder.h,
// data/release/db_writer.h): written, read back with read_db_struct and, where Debian's
// python3-scipy is installed, with scipy.io.loadmat as pytorch-NetVlad reads them.

#include "seqmatchnet/data/release/db_writer.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "seqmatchnet/common/sha256.h"
#include "seqmatchnet/data/io/npy.h"
#include "seqmatchnet/data/release/db_struct.h"
#include "seqmatchnet/data/route/traversal_folder.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::error_of;

class RouteReleaseDbTest : public test::TempFolderTest {
 protected:
  RouteReleaseDbTest() : TempFolderTest("seqmatchnet_route_db_") {}

  // A traversal folder DIR/<name> of `frames` frames with images DIR/images/<name>/<i>.jpg (names
  // from `names` when given), east along a line from `start`, two sequences, UTM `zone`.
  TraversalFolder write_traversal(const std::string& name, int frames, double start, int zone, bool north = true,
                                  const std::vector<std::string>& names = {}) {
    const std::string source = write_file(name + ".csv", "x,y\n0,0\n");  // the source hashed into traversal.yaml
    GpsTrack track;
    track.source = source;
    track.projected = zone != 0;
    track.zone = zone;
    track.north = north;
    track.has_times = true;
    track.fixes.resize(2);
    BuiltRoute route;
    route.has_times = true;
    for (int i = 0; i < frames; ++i) {
      RouteFrame f;
      const std::string file = names.empty() ? std::to_string(i) + ".jpg" : names[static_cast<size_t>(i)];
      f.file = (dir() / "images" / name / file).string();
      f.name = f.file;
      f.t = 100 + i * 0.5;
      f.easting = start + 2.25 * i;
      f.northing = 5000000.125 - i;
      route.frames.push_back(f);
      const int64_t split = frames / 2;
      route.seq_bounds.push_back(i < split ? std::make_pair(int64_t{0}, split) : std::make_pair(split, int64_t{frames}));
    }
    route.dropped_spacing = 4;
    RouteOptions o;
    o.every_metres = 2;
    write_traversal_folder(path(name), name, route, track, {source}, o);
    return read_traversal_folder(path(name));
  }
};

TEST_F(RouteReleaseDbTest, TraversalFolderRoundTrips) {
  const TraversalFolder t = write_traversal("ref", 4, 1000, 32);
  EXPECT_EQ(t.name, "ref");
  EXPECT_EQ(t.frames, 4);
  EXPECT_EQ(t.zone, 32);
  EXPECT_TRUE(t.north);
  EXPECT_TRUE(t.projected);
  EXPECT_EQ(t.timestamps, path("ref/timestamps.npy"));
  EXPECT_EQ(read_traversal_images(t),
            (std::vector<std::string>{"../images/ref/0.jpg", "../images/ref/1.jpg", "../images/ref/2.jpg", "../images/ref/3.jpg"}));
  const Matrix<double> p = read_traversal_positions(t);
  EXPECT_EQ(p(3, 0), 1000 + 3 * 2.25);
  EXPECT_EQ(p(3, 1), 5000000.125 - 3);
  const auto bounds = read_traversal_seq_bounds(t);
  EXPECT_EQ(bounds, (std::vector<std::pair<int64_t, int64_t>>{{0, 2}, {0, 2}, {2, 4}, {2, 4}}));
  EXPECT_EQ(read_npy_float64(t.timestamps)(2, 0), 101.0);
  const std::string yaml = test::read_file(path("ref/traversal.yaml"));
  EXPECT_TRUE(contains(yaml, "projection: UTM"));
  EXPECT_TRUE(contains(yaml, "hemisphere: north"));
  EXPECT_TRUE(contains(yaml, "sequences: 2"));
  EXPECT_TRUE(contains(yaml, "spacing: 4"));
  EXPECT_TRUE(contains(yaml, "every_metres: 2"));
  // The SHA-256 of "x,y\n0,0\n", the source file.
  EXPECT_TRUE(contains(yaml, "sha256: " + sha256_hex("x,y\n0,0\n")));

  // Written again into the same folder: replaced, not refused.
  EXPECT_NO_THROW(write_traversal("ref", 3, 0, 32));
  EXPECT_EQ(read_traversal_folder(path("ref")).frames, 3);
}

TEST_F(RouteReleaseDbTest, TraversalFolderErrors) {
  fs::create_directories(path("other"));
  write_file("other/notes.txt", "mine\n");
  const std::string refused = error_of([&] { write_traversal("other", 2, 0, 32); });
  EXPECT_TRUE(contains(refused, path("other") + "/: holds 'notes.txt', which is not part of a traversal folder")) << refused;
  EXPECT_EQ(test::read_file(path("other/notes.txt")), "mine\n");

  EXPECT_EQ(error_of([&] { read_traversal_folder(path("none")); }), path("none") + "/: folder not found");
  fs::create_directories(path("empty"));
  EXPECT_EQ(error_of([&] { read_traversal_folder(path("empty")); }),
            path("empty") + "/: no traversal.yaml (expected a traversal folder written by the route builder)");

  write_traversal("t", 4, 0, 32);
  write_file("t/images.txt", "a.jpg\nb.jpg\n");
  EXPECT_EQ(error_of([&] { read_traversal_folder(path("t")); }),
            path("t/images.txt") + " has 2 lines, expected frames = 4 (traversal.yaml)");
  write_traversal("t", 4, 0, 32);
  fs::remove(path("t/positions.npy"));
  EXPECT_TRUE(contains(error_of([&] { read_traversal_folder(path("t")); }), path("t/positions.npy") + ": file not found"));
  write_traversal("t", 4, 0, 32);
  write_npy(path("t/seq_bounds.npy"), Matrix<int64_t>(4, 2, 0));
  EXPECT_EQ(error_of([&] { read_traversal_folder(path("t")); }),
            path("t/seq_bounds.npy") + ": frame 0 has bounds [0, 0), expected a [start, end) around it within [0, 4]");
}

TEST_F(RouteReleaseDbTest, DbStructRoundTripsThroughReadDbStruct) {
  const TraversalFolder r = write_traversal("r", 4, 1000, 32);
  const TraversalFolder q = write_traversal("q", 3, 1001.5, 32, true, {"zürich-1.jpg", "b.jpg", "c.jpg"});
  const DbStruct made = make_db_struct(r, q, "test", "myroute", 25, 10);
  const std::string db_path = path("myroute_test.db");
  write_db_struct(db_path, made);
  EXPECT_EQ(files_in_dir(), 5u) << "a temporary was left behind";  // r/, q/, r.csv, q.csv and the .db
  const DbStruct read = read_db_struct(db_path);
  EXPECT_EQ(read.which_set, "test");
  EXPECT_EQ(read.dataset, "myroute");
  EXPECT_EQ(read.db_image_fns, read_traversal_images(r));
  EXPECT_EQ(read.q_image_fns, (std::vector<std::string>{"../images/q/zürich-1.jpg", "../images/q/b.jpg", "../images/q/c.jpg"}));
  EXPECT_EQ(read.num_images, 4);
  EXPECT_EQ(read.num_queries, 3);
  EXPECT_EQ(read.pos_dist_thr, 25.0);
  EXPECT_EQ(read.pos_dist_sq_thr, 625.0);
  EXPECT_EQ(read.non_triv_pos_dist_sq_thr, 100.0);
  EXPECT_EQ(read.utm_db.rows, 4);
  EXPECT_EQ(read.utm_db.cols, 2);
  EXPECT_EQ(read.utm_db.values, read_traversal_positions(r).values);
  EXPECT_EQ(read.utm_q.values, read_traversal_positions(q).values);
  EXPECT_EQ(read.utm_q(2, 0), 1001.5 + 2 * 2.25);
}

TEST_F(RouteReleaseDbTest, TraversalsInDifferentZonesAreRefused) {
  const TraversalFolder r = write_traversal("r", 2, 0, 32);
  const TraversalFolder q = write_traversal("q", 2, 0, 33);
  EXPECT_EQ(error_of([&] { make_db_struct(r, q, "test", "x"); }),
            path("q") + "/: UTM zone 33N, expected 32N like " + path("r") +
                "/ (the two traversals of one route must share coordinates)");
  const TraversalFolder south = write_traversal("s", 2, 0, 32, false);
  EXPECT_TRUE(contains(error_of([&] { make_db_struct(r, south, "test", "x"); }), "UTM zone 32S, expected 32N like"));
  const TraversalFolder metres = write_traversal("m", 2, 0, 0);
  EXPECT_TRUE(contains(error_of([&] { make_db_struct(r, metres, "test", "x"); }),
                       "/: x, y metres without projection, expected UTM zone 32N like"));
  EXPECT_EQ(error_of([&] { make_db_struct(r, r, "test", "x", -1); }), "eval_radius is -1, expected a radius > 0 in metres");
}

TEST_F(RouteReleaseDbTest, SideFilesAsTheReleasesMslsFiles) {
  const TraversalFolder r = write_traversal("r", 4, 0, 32);
  const TraversalFolder q = write_traversal("q", 3, 0, 32);
  write_release_side_files(path("structFiles"), "myroute", r, q);
  EXPECT_EQ(test::read_file(path("structFiles/imageNamesFiles/myroute_database_imageNames.txt")),
            "../images/r/0.jpg\n../images/r/1.jpg\n../images/r/2.jpg\n../images/r/3.jpg\n");
  EXPECT_EQ(test::read_file(path("structFiles/imageNamesFiles/myroute_query_imageNames.txt")),
            "../images/q/0.jpg\n../images/q/1.jpg\n../images/q/2.jpg\n");
  EXPECT_EQ(test::read_file(path("structFiles/seqBoundsFiles/myroute_database_seqBounds.txt")), "0 2\n0 2\n2 4\n2 4\n");
  EXPECT_EQ(test::read_file(path("structFiles/seqBoundsFiles/myroute_query_seqBounds.txt")), "0 1\n1 3\n1 3\n");
}

TEST_F(RouteReleaseDbTest, ScipyReadsTheStructAsPytorchNetVladDoes) {
  if (std::system("/usr/bin/python3 -c 'import scipy.io' >/dev/null 2>&1") != 0) {
    std::cout << "skipped: no python3-scipy (scripts/install-deps.sh installs it)\n";
    return;
  }
  const TraversalFolder r = write_traversal("r", 4, 1000.1, 32);
  const TraversalFolder q = write_traversal("q", 3, 1001.7, 32, true, {"zürich-1.jpg", "b.jpg", "c.jpg"});
  const DbStruct db = make_db_struct(r, q, "train", "myroute", 25, 10);
  write_db_struct(path("x.db"), db);
  const auto rows_of = [](const Matrix<double>& m) {  // [N, dims] -> [dims][N], as utmDb is stored
    std::vector<std::vector<double>> out(static_cast<size_t>(m.cols));
    for (int64_t i = 0; i < m.rows; ++i) {
      for (int64_t d = 0; d < m.cols; ++d) out[static_cast<size_t>(d)].push_back(m(i, d));
    }
    return out;
  };
  const nlohmann::json expected = {{"whichSet", db.which_set},       {"dataset", db.dataset},
                                   {"dbImageFns", db.db_image_fns},  {"qImageFns", db.q_image_fns},
                                   {"numImages", db.num_images},     {"numQueries", db.num_queries},
                                   {"posDistThr", db.pos_dist_thr},  {"posDistSqThr", db.pos_dist_sq_thr},
                                   {"nonTrivPosDistSqThr", db.non_triv_pos_dist_sq_thr},
                                   {"utmDb", rows_of(db.utm_db)},    {"utmQ", rows_of(db.utm_q)}};
  std::ofstream(path("expected.json")) << expected.dump();
  const std::string cmd = "/usr/bin/python3 " SEQMATCHNET_SOURCE_DIR "/tests/python/check_db_struct.py " + path("x.db") +
                          " " + path("expected.json");
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

}  // namespace
}  // namespace seqmatchnet
