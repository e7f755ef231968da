// localize's rows as files: CSV and JSONL, quoting, skipped rows, and folders watched with --follow.

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "seqmatchnet/common/stop_request.h"
#include "seqmatchnet/localize/frame_feed.h"
#include "seqmatchnet/localize/row_writer.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;

class RowWriterTest : public test::TempFolderTest {
 protected:
  RowWriterTest() : TempFolderTest("row_writer_") {}
};

LocalizedFrame example_row() {
  LocalizedFrame r;
  r.frame = 7;
  r.name = "cam,front/0007.png";
  r.time = 12.5;
  r.state = LocalizerState::kLocalised;
  r.search = SearchMode::kTrack;
  r.window = 5;
  r.reference = 420;
  r.reference_name = "say \"cheese\".jpg";
  r.x = 569012.25;
  r.y = 7034001.5;
  r.distance = 0.3125f;
  r.confidence = 0.25;
  r.accepted = true;
  r.latency_ms = 1.23456;
  r.spread_xx = 4;
  r.spread_xy = 0;
  r.spread_yy = 1;
  r.near_best = 3;
  r.top_references = {420, 421};
  r.top_distances = {0.3125, 0.5};
  return r;
}

TEST_F(RowWriterTest, CsvRowsWithQuotingEmptyNumbersAndTopK) {
  {
    RowWriter w(path("out.csv"), 2);
    w.write(example_row());
    LocalizedFrame skipped;
    skipped.frame = 8;
    skipped.name = "0008.png";
    skipped.state = LocalizerState::kSkipped;
    skipped.error = "0008.png: cannot decode: not an image OpenCV reads, or truncated";
    w.write(skipped);
    EXPECT_EQ(w.rows(), 2);
  }
  EXPECT_EQ(test::read_file(path("out.csv")),
            "frame,name,time,state,search,window,reference,reference_name,x,y,lat,lon,distance,confidence,accepted,"
            "latency_ms,spread_xx,spread_xy,spread_yy,near_best,top1_reference,top1_distance,top2_reference,top2_distance,"
            "error\n"
            "7,\"cam,front/0007.png\",12.5,localised,track,5,420,\"say \"\"cheese\"\".jpg\",569012.25,7034001.5,,,0.3125,"
            "0.25,1,1.235,4,0,1,3,420,0.3125,421,0.5,\n"
            "8,0008.png,,skipped,,,,,,,,,,,,,,,,,,,,,\"0008.png: cannot decode: not an image OpenCV reads, or truncated\"\n");
}

TEST_F(RowWriterTest, JsonlRowsReadBack) {
  {
    RowWriter w(path("out.jsonl"), 2);
    w.write(example_row());
  }
  const nlohmann::json j = nlohmann::json::parse(test::read_file(path("out.jsonl")));
  EXPECT_EQ(j["name"], "cam,front/0007.png");
  EXPECT_EQ(j["state"], "localised");
  EXPECT_EQ(j["reference"], 420);
  EXPECT_TRUE(j["lat"].is_null());
  EXPECT_EQ(j["accepted"], true);
  EXPECT_EQ(j["top_references"], nlohmann::json::array({420, 421}));
  EXPECT_DOUBLE_EQ(j["x"].get<double>(), 569012.25);
}

TEST_F(RowWriterTest, RefusesAnotherExtensionOrAMissingFolder) {
  EXPECT_EQ(test::error_of([&] { RowWriter w(path("out.txt"), 0); }),
            path("out.txt") + ": expected an output file ending in .csv or .jsonl");
  EXPECT_TRUE(test::contains(test::error_of([&] { RowWriter w(path("no/such/out.csv"), 0); }),
                             "out.csv: cannot write: No such file or directory"));
}

TEST_F(RowWriterTest, AFolderInNameOrderWithTheUnreadableFrameNamed) {
  fs::create_directories(path("frames"));
  const cv::Mat grey(32, 64, CV_8UC1, cv::Scalar(90));
  for (const char* name : {"f10.png", "f9.png", "f11.png"}) ASSERT_TRUE(cv::imwrite(path(std::string("frames/") + name), grey));
  write_file("frames/f12.png", "\x89PNG\r\n\x1a\n truncated");
  write_file("frames/notes.txt", "not a frame");
  FrameFeed feed(path("frames"), false);
  EXPECT_EQ(feed.known_frames(), 4);
  std::vector<std::string> names;
  ArrivedFrame f;
  while (feed.next(f)) {
    names.push_back(f.name);
    EXPECT_EQ(f.image.empty(), f.name == "f12.png") << f.name;
    if (f.name == "f12.png") {
      EXPECT_TRUE(test::contains(f.error, "f12.png")) << f.error;
    }
    EXPECT_TRUE(std::isfinite(f.time));
  }
  EXPECT_EQ(names, (std::vector<std::string>{"f9.png", "f10.png", "f11.png", "f12.png"}));
  EXPECT_TRUE(test::contains(test::error_of([&] { FrameFeed bad(path("frames/f9.png"), true); }),
                             "--follow: watches a folder of images"));
}

TEST_F(RowWriterTest, AFollowedFolderGivesNewFilesUntilAStopIsRequested) {
  fs::create_directories(path("live"));
  const cv::Mat grey(32, 64, CV_8UC1, cv::Scalar(90));
  ASSERT_TRUE(cv::imwrite(path("live/0001.png"), grey));
  clear_stop_request();
  std::thread camera([&] {
    for (int i = 2; i <= 4; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(60));
      // Written elsewhere and renamed in, as a camera should.
      ASSERT_TRUE(cv::imwrite(path("tmp.png"), grey));
      fs::rename(path("tmp.png"), path("live/000" + std::to_string(i) + ".png"));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    request_stop();
  });
  FrameFeed feed(path("live"), true, 0.02);
  std::vector<std::string> names;
  ArrivedFrame f;
  while (feed.next(f)) names.push_back(f.name);
  camera.join();
  clear_stop_request();
  EXPECT_EQ(names, (std::vector<std::string>{"0001.png", "0002.png", "0003.png", "0004.png"}));
}

}  // namespace
}  // namespace seqmatchnet
