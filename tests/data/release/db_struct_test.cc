#include "seqmatchnet/data/release/db_struct.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/support/release_data.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

using test::contains;
using test::error_of;
using test::release_struct;

const std::vector<std::string> kDbFiles = {
    "nordland_train_d-40_d2-10.db",
    "nordland_val_d-1_d2-1.db",
    "nordland_test_d-1_d2-1.db",
    "oxford-v1.0_2015-03-17-11-08-44_2014-12-16-18-44-24_train_d-20_d2-5.db",
    "oxford-v1.0_2015-03-17-11-08-44_2014-12-16-18-44-24_test_d-10_d2-5.db",
    "oxford-pnv_2015-03-17-11-08-44_2014-12-16-18-44-24_train_d-20_d2-5.db",
    "oxford-pnv_2015-03-17-11-08-44_2014-12-16-18-44-24_test_d-25_d2-5.db",
    "msls_amman_d-20_d2-5.db",
    "msls_austin_d-20_d2-5.db",
    "msls_melbourne_d-20_d2-5.db",
};

TEST(ReleaseDbStruct, EveryReleasedFileReadsWithConsistentCounts) {
  SKIP_WITHOUT_RELEASE();
  for (const std::string& name : kDbFiles) {
    SCOPED_TRACE(name);
    const DbStruct s = read_db_struct(release_struct(name));
    EXPECT_GT(s.num_images, 0);
    EXPECT_GT(s.num_queries, 0);
    EXPECT_EQ(static_cast<int64_t>(s.db_image_fns.size()), s.num_images);
    EXPECT_EQ(static_cast<int64_t>(s.q_image_fns.size()), s.num_queries);
    EXPECT_EQ(s.utm_db.rows, s.num_images);
    EXPECT_EQ(s.utm_q.rows, s.num_queries);
    EXPECT_EQ(s.utm_db.cols, s.utm_q.cols);
    EXPECT_DOUBLE_EQ(s.pos_dist_sq_thr, s.pos_dist_thr * s.pos_dist_thr);
    EXPECT_FALSE(s.db_image_fns.front().empty());
    EXPECT_TRUE(s.which_set == "train" || s.which_set == "val" || s.which_set == "test") << s.which_set;
  }
}

TEST(ReleaseDbStruct, NordlandTrainPositionsAreFrameIndices) {
  SKIP_WITHOUT_RELEASE();
  const DbStruct s = read_db_struct(release_struct("nordland_train_d-40_d2-10.db"));
  EXPECT_EQ(s.which_set, "train");
  EXPECT_EQ(s.dataset, "nordland");
  ASSERT_EQ(s.num_images, 15000);
  ASSERT_EQ(s.num_queries, 15000);
  ASSERT_EQ(s.utm_db.cols, 1);  // stored as an int64 [1, 15000] row
  for (int64_t i = 0; i < s.num_images; ++i) {
    ASSERT_EQ(s.utm_db(i, 0), static_cast<double>(i)) << "frame " << i;
    ASSERT_EQ(s.utm_q(i, 0), static_cast<double>(i)) << "frame " << i;
  }
  // Names are the original footage's file names, not frame numbers: the clean set skips frames.
  EXPECT_EQ(s.db_image_fns.front(), "images-00202.png");
  EXPECT_EQ(s.db_image_fns.back(), "images-19050.png");
  EXPECT_EQ(s.db_image_fns, s.q_image_fns);  // both seasons share names
  EXPECT_DOUBLE_EQ(s.pos_dist_thr, 40);
  EXPECT_DOUBLE_EQ(std::sqrt(s.non_triv_pos_dist_sq_thr), 10);
}

TEST(ReleaseDbStruct, NordlandTestAndValHoldTheirIndexRanges) {
  SKIP_WITHOUT_RELEASE();
  for (const auto& [name, begin] : {std::pair{"nordland_test_d-1_d2-1.db", 15100}, {"nordland_val_d-1_d2-1.db", 18200}}) {
    SCOPED_TRACE(name);
    const DbStruct s = read_db_struct(release_struct(name));
    ASSERT_EQ(s.num_images, 3000);
    EXPECT_EQ(s.utm_db(0, 0), begin);
    EXPECT_EQ(s.utm_db(2999, 0), begin + 2999);
    EXPECT_DOUBLE_EQ(s.pos_dist_thr, 1);  // "d-1": the test structs' own radius is 1 frame
  }
}

TEST(ReleaseDbStruct, RadiiPerFile) {
  SKIP_WITHOUT_RELEASE();
  struct Expected {
    const char* file;
    double pos, non_triv;
  };
  for (const Expected& e : {Expected{"oxford-v1.0_2015-03-17-11-08-44_2014-12-16-18-44-24_train_d-20_d2-5.db", 20, 5},
                            Expected{"oxford-v1.0_2015-03-17-11-08-44_2014-12-16-18-44-24_test_d-10_d2-5.db", 10, 5},
                            Expected{"oxford-pnv_2015-03-17-11-08-44_2014-12-16-18-44-24_train_d-20_d2-5.db", 20, 5},
                            Expected{"oxford-pnv_2015-03-17-11-08-44_2014-12-16-18-44-24_test_d-25_d2-5.db", 25, 5},
                            // MSLS: "d-20_d2-5" in the names, but the files hold 10 m for both.
                            Expected{"msls_amman_d-20_d2-5.db", 10, 10}, Expected{"msls_melbourne_d-20_d2-5.db", 10, 10}}) {
    SCOPED_TRACE(e.file);
    const DbStruct s = read_db_struct(release_struct(e.file));
    EXPECT_DOUBLE_EQ(s.pos_dist_thr, e.pos);
    EXPECT_DOUBLE_EQ(std::sqrt(s.non_triv_pos_dist_sq_thr), e.non_triv);
    EXPECT_EQ(s.utm_db.cols, 2);  // metres
  }
}

class ReleaseDbStructBadInput : public test::TempFolderTest {
 protected:
  ReleaseDbStructBadInput() : TempFolderTest("seqmatchnet_dbstruct_") {}
};

TEST_F(ReleaseDbStructBadInput, MissingFile) {
  const std::string p = path("nope.db");
  const std::string e = error_of([&] { read_db_struct(p); });
  EXPECT_TRUE(contains(e, p));
  EXPECT_TRUE(contains(e, "file not found"));
}

TEST_F(ReleaseDbStructBadInput, NotAMatFile) {
  const std::string p = write_file("text.db", "this is not a MAT-file, just some text long enough to have a header");
  const std::string e = error_of([&] { read_db_struct(p); });
  EXPECT_TRUE(contains(e, p));
  EXPECT_TRUE(contains(e, "not a MATLAB MAT-file"));
}

TEST_F(ReleaseDbStructBadInput, EmptyFile) {
  const std::string p = write_file("empty.db", "");
  EXPECT_TRUE(contains(error_of([&] { read_db_struct(p); }), p));
}

TEST_F(ReleaseDbStructBadInput, TruncatedReleaseFile) {
  SKIP_WITHOUT_RELEASE();
  std::ifstream in(release_struct("nordland_val_d-1_d2-1.db"), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string p = write_file("cut.db", bytes.substr(0, bytes.size() / 2));
  EXPECT_TRUE(contains(error_of([&] { read_db_struct(p); }), p));
}

}  // namespace
}  // namespace seqmatchnet
