#include "seqmatchnet/data/release/release_layout.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "tests/support/release_data.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::error_of;
using test::release_root;

int64_t frames_in(const FrameRanges& r) {
  int64_t n = 0;
  for (const auto& [b, e] : r) n += e - b;
  return n;
}

// What the release's pickled splitInds.npz holds for one index array (read with numpy once).
struct NpzFacts {
  int64_t count, first, last, gaps;
};

void expect_facts(const FrameRanges& r, const NpzFacts& f) {
  ASSERT_FALSE(r.empty());
  EXPECT_EQ(frames_in(r), f.count);
  EXPECT_EQ(r.front().first, f.first);
  EXPECT_EQ(r.back().second - 1, f.last);
  EXPECT_EQ(static_cast<int64_t>(r.size()) - 1, f.gaps);
}

TEST(ReleaseLayout, FrameRangesFromIndices) {
  EXPECT_EQ(to_frame_ranges({9, 3, 4, 5, 4}), (FrameRanges{{3, 6}, {9, 10}}));
  EXPECT_TRUE(to_frame_ranges({}).empty());
}

TEST(ReleaseLayout, PresetsAndUnknownName) {
  EXPECT_EQ(release_presets().size(), 7u);
  EXPECT_EQ(find_release_preset("oxford-pnv").test_struct,
            "oxford-pnv_2015-03-17-11-08-44_2014-12-16-18-44-24_test_d-25_d2-5.db");
  const std::string e = error_of([] { find_release_preset("nordland-xx"); });
  EXPECT_TRUE(contains(e, "data.seqnet_release.dataset"));
  EXPECT_TRUE(contains(e, "'nordland-xx'"));
  EXPECT_TRUE(contains(e, "nordland-sw, nordland-sf, oxford-v1.0, oxford-pnv, msls-amman, msls-austin, msls-melbourne"));
  EXPECT_TRUE(contains(error_of([] { resolve_release("/tmp", "msls-paris", "netvlad-pytorch"); }), "'msls-paris'"));
}

TEST(ReleaseLayout, NordlandSplitsAreTheDocumentedIndexRanges) {
  SKIP_WITHOUT_RELEASE();
  for (const char* name : {"nordland-sw", "nordland-sf"}) {
    SCOPED_TRACE(name);
    const ResolvedRelease r = resolve_release(release_root(), name, "netvlad-pytorch");
    EXPECT_EQ(r.reference.rows, 27592);
    EXPECT_EQ(r.query.rows, 27592);
    EXPECT_EQ(r.train.reference, (FrameRanges{{0, 15000}}));
    EXPECT_EQ(r.train.query, (FrameRanges{{0, 15000}}));
    EXPECT_EQ(r.test.reference, (FrameRanges{{15100, 18100}}));
    EXPECT_EQ(r.test.query, (FrameRanges{{15100, 18100}}));
    EXPECT_EQ(r.val.reference, (FrameRanges{{18200, 21200}}));
    EXPECT_EQ(r.val.query, (FrameRanges{{18200, 21200}}));
    EXPECT_DOUBLE_EQ(r.train_positive, 10);
    EXPECT_DOUBLE_EQ(r.train_negative, 40);
    EXPECT_DOUBLE_EQ(r.eval_radius, 10);
    ASSERT_EQ(r.reference.positions.cols, 1);
    // Positions are the frame index where a split covers the frame, NaN in the gaps between.
    for (const int64_t i : {0, 14999, 15100, 18099, 18200, 21199}) EXPECT_EQ(r.query.positions(i, 0), i);
    for (const int64_t i : {15000, 15099, 18150, 21200, 27591}) EXPECT_TRUE(std::isnan(r.reference.positions(i, 0)));
    EXPECT_TRUE(r.reference.seq_bounds.empty());
    EXPECT_TRUE(contains(r.reference.files.descriptors, std::string("descData/netvlad-pytorch/nordland-clean-") +
                                                            (name == std::string("nordland-sw") ? "summer" : "spring")));
  }
}

TEST(ReleaseLayout, OxfordV1SplitsMatchTheReleasedNpz) {
  SKIP_WITHOUT_RELEASE();
  const ResolvedRelease r = resolve_release(release_root(), "oxford-v1.0", "netvlad-pytorch");
  EXPECT_EQ(r.reference.rows, 4599);
  EXPECT_EQ(r.query.rows, 4550);
  expect_facts(r.train.reference, {2981, 0, 4598, 1});
  expect_facts(r.train.query, {2931, 0, 4549, 1});
  EXPECT_EQ(r.test.reference, (FrameRanges{{2410, 3984}}));
  EXPECT_EQ(r.test.query, (FrameRanges{{2361, 3937}}));
  EXPECT_EQ(r.val.reference, r.test.reference);
  EXPECT_EQ(r.val.query, r.test.query);
  EXPECT_DOUBLE_EQ(r.train_positive, 5);
  EXPECT_DOUBLE_EQ(r.train_negative, 20);
  EXPECT_DOUBLE_EQ(r.eval_radius, 10);
  ASSERT_EQ(r.reference.positions.cols, 2);
  EXPECT_NEAR(r.reference.positions(0, 0), 5735845.50, 0.01);  // northing, easting in metres
  EXPECT_NEAR(r.reference.positions(0, 1), 619994.97, 0.01);
}

TEST(ReleaseLayout, OxfordPnvSplitsMatchTheReleasedNpz) {
  SKIP_WITHOUT_RELEASE();
  const ResolvedRelease r = resolve_release(release_root(), "oxford-pnv", "netvlad-pytorch");
  expect_facts(r.train.reference, {3029, 12, 4579, 9});
  expect_facts(r.train.query, {2971, 17, 4528, 9});
  expect_facts(r.test.reference, {1570, 0, 4598, 10});
  expect_facts(r.test.query, {1579, 0, 4549, 10});
  EXPECT_EQ(r.val.reference, r.test.reference);
  EXPECT_DOUBLE_EQ(r.train_negative, 20);
  EXPECT_DOUBLE_EQ(r.train_positive, 5);
}

TEST(ReleaseLayout, MslsCityIsOneSplitWithSequenceBounds) {
  SKIP_WITHOUT_RELEASE();
  struct City {
    const char* name;
    int64_t database, query;
  };
  for (const City& c : {City{"msls-amman", 953, 835}, City{"msls-austin", 4927, 1732}, City{"msls-melbourne", 4973, 4474}}) {
    SCOPED_TRACE(c.name);
    const ResolvedRelease r = resolve_release(release_root(), c.name, "netvlad-pytorch");
    EXPECT_EQ(r.reference.rows, c.database);
    EXPECT_EQ(r.query.rows, c.query);
    for (const ResolvedReleaseSplit* s : {&r.train, &r.val, &r.test}) {
      EXPECT_EQ(s->reference, (FrameRanges{{0, c.database}}));
      EXPECT_EQ(s->query, (FrameRanges{{0, c.query}}));
    }
    EXPECT_DOUBLE_EQ(r.eval_radius, 20);
    EXPECT_DOUBLE_EQ(r.train_negative, 10);
    EXPECT_DOUBLE_EQ(r.train_positive, 10);
    for (const ResolvedReleaseTraversal* t : {&r.reference, &r.query}) {
      ASSERT_EQ(t->seq_bounds.rows, t->rows);
      int64_t sequences = 0;
      for (int64_t i = 0; i < t->rows; ++i) {
        EXPECT_LE(t->seq_bounds(i, 0), i);
        EXPECT_LT(i, t->seq_bounds(i, 1));  // end is exclusive: the last frame of a sequence is end - 1
        if (t->seq_bounds(i, 0) == i) {
          ++sequences;
          if (i > 0) {
            EXPECT_EQ(t->seq_bounds(i - 1, 1), i);  // sequences tile the traversal
          }
        }
        EXPECT_FALSE(std::isnan(t->positions(i, 0)));
      }
      EXPECT_EQ(t->seq_bounds(t->rows - 1, 1), t->rows);
      EXPECT_GT(sequences, 1);
    }
  }
}

class ReleaseLayoutBadInput : public test::TempFolderTest {
 protected:
  ReleaseLayoutBadInput() : TempFolderTest("seqmatchnet_layout_") {}
  // A release root whose structFiles holds links to the real files except `replaced`, which
  // the test writes itself.
  fs::path copy_release_except(const std::string& replaced) {
    const fs::path structs = dir() / "structFiles";
    fs::create_directories(structs);
    for (const auto& entry : fs::recursive_directory_iterator(test::release_root() + "/structFiles")) {
      const fs::path rel = fs::relative(entry.path(), test::release_root() + "/structFiles");
      if (entry.is_directory()) {
        fs::create_directories(structs / rel);
      } else if (rel.string() != replaced) {
        fs::create_symlink(entry.path(), structs / rel);
      }
    }
    return structs / replaced;
  }
};

TEST_F(ReleaseLayoutBadInput, MissingRootNamesTheFolder) {
  const std::string e = error_of([&] { resolve_release(path("nothing"), "nordland-sw", "netvlad-pytorch"); });
  EXPECT_TRUE(contains(e, path("nothing") + "/structFiles"));
  EXPECT_TRUE(contains(e, "folder not found"));
}

TEST_F(ReleaseLayoutBadInput, MissingStructFile) {
  SKIP_WITHOUT_RELEASE();
  copy_release_except("nordland_val_d-1_d2-1.db");
  const std::string e = error_of([&] { resolve_release(dir().string(), "nordland-sw", "netvlad-pytorch"); });
  EXPECT_TRUE(contains(e, "nordland_val_d-1_d2-1.db: file not found"));
}

TEST_F(ReleaseLayoutBadInput, StructThatIsNotAMatFile) {
  SKIP_WITHOUT_RELEASE();
  const fs::path p = copy_release_except("msls_amman_d-20_d2-5.db");
  write_file("structFiles/msls_amman_d-20_d2-5.db", "not a mat file");
  const std::string e = error_of([&] { resolve_release(dir().string(), "msls-amman", "netvlad-pytorch"); });
  EXPECT_TRUE(contains(e, p.string()));
  EXPECT_TRUE(contains(e, "not a MATLAB MAT-file"));
}

TEST_F(ReleaseLayoutBadInput, StructNameMissingFromNamesFileNamesBothFiles) {
  SKIP_WITHOUT_RELEASE();
  const fs::path names = copy_release_except("imageNamesFiles/msls_amman_query_imageNames.txt");
  write_file("structFiles/imageNamesFiles/msls_amman_query_imageNames.txt", "a.jpg\nb.jpg\n");
  const std::string e = error_of([&] { resolve_release(dir().string(), "msls-amman", "netvlad-pytorch"); });
  EXPECT_TRUE(contains(e, "msls_amman_d-20_d2-5.db"));
  EXPECT_TRUE(contains(e, "qImageFns{0}"));
  EXPECT_TRUE(contains(e, names.string()));
}

TEST_F(ReleaseLayoutBadInput, SeqBoundsWithTheWrongRowCount) {
  SKIP_WITHOUT_RELEASE();
  const fs::path bounds = copy_release_except("seqBoundsFiles/msls_amman_database_seqBounds.txt");
  write_file("structFiles/seqBoundsFiles/msls_amman_database_seqBounds.txt", "0 2\n0 2\n");
  const std::string e = error_of([&] { resolve_release(dir().string(), "msls-amman", "netvlad-pytorch"); });
  EXPECT_TRUE(contains(e, bounds.string()));
  EXPECT_TRUE(contains(e, "expected [953, 2]"));
}

}  // namespace
}  // namespace seqmatchnet
