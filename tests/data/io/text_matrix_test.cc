#include "seqmatchnet/data/io/text_matrix.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "seqmatchnet/common/error.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

using test::contains;
using test::error_of;

class TextMatrixTest : public test::TempFolderTest {
 protected:
  TextMatrixTest() : TempFolderTest("seqmatchnet_text_") {}
};

TEST_F(TextMatrixTest, CommasSpacesCommentsAndBlankLines) {
  const std::string p = write_file("pos.csv",
                                   "# easting, northing\n"
                                   "1.5,2\n"
                                   "\n"
                                   "  -3e2 \t 4.25  \n"
                                   "   # indented comment\n"
                                   "+5 , 6\r\n"
                                   "7,\t-0.125");  // no final newline
  const Matrix<double> m = read_text_matrix(p);
  EXPECT_EQ(m.rows, 4);
  EXPECT_EQ(m.cols, 2);
  EXPECT_EQ(m.values, (std::vector<double>{1.5, 2, -300, 4.25, 5, 6, 7, -0.125}));
}

TEST_F(TextMatrixTest, SingleColumn) {
  const Matrix<double> m = read_text_matrix(write_file("idx.txt", "0\n1\n2\n10\n"));
  EXPECT_EQ(m.rows, 4);
  EXPECT_EQ(m.cols, 1);
  EXPECT_EQ(m.values, (std::vector<double>{0, 1, 2, 10}));
}

TEST_F(TextMatrixTest, HeaderLineIsSkipped) {
  const Matrix<double> m = read_text_matrix(write_file("pos.csv", "\xEF\xBB\xBFx,y,z\n1,2,3\n4,5,6\n"));
  EXPECT_EQ(m.rows, 2);
  EXPECT_EQ(m.cols, 3);
  EXPECT_EQ(m.values, (std::vector<double>{1, 2, 3, 4, 5, 6}));
}

TEST_F(TextMatrixTest, RaggedRowNamesTheLine) {
  const std::string p = write_file("pos.csv", "# comment\n1,2\n3,4\n\n5,6\n7,8\n9,10,11\n");
  const std::string message = error_of([&] { read_text_matrix(p); });
  EXPECT_TRUE(contains(message, "pos.csv:7: expected 2 numbers like line 2, found 3"));
}

TEST_F(TextMatrixTest, RaggedRowAfterHeaderCountsFromTheFirstDataLine) {
  const std::string p = write_file("b.txt", "start end\n0 5\n5\n");
  EXPECT_TRUE(contains(error_of([&] { read_text_matrix(p); }), "b.txt:3: expected 2 numbers like line 2, found 1"));
}

TEST_F(TextMatrixTest, NonNumericCellLaterIsAnError) {
  const std::string p = write_file("pos.csv", "x,y\n1,2\n3,abc\n");
  EXPECT_TRUE(contains(error_of([&] { read_text_matrix(p); }), "pos.csv:3: 'abc' is not a number (column 2)"));
}

TEST_F(TextMatrixTest, SecondHeaderIsAnError) {
  const std::string p = write_file("pos.csv", "x,y\neasting,northing\n1,2\n");
  EXPECT_TRUE(contains(error_of([&] { read_text_matrix(p); }), "pos.csv:2: 'easting' is not a number (column 1)"));
}

TEST_F(TextMatrixTest, NanAndInfNameTheLine) {
  EXPECT_TRUE(contains(error_of([&] { read_text_matrix(write_file("n.csv", "1,2\nnan,3\n")); }),
                       "n.csv:2: 'nan' in column 1, expected a finite number"));
  EXPECT_TRUE(contains(error_of([&] { read_text_matrix(write_file("i.csv", "1 2\n3 4\n5 -inf\n")); }),
                       "i.csv:3: '-inf' in column 2, expected a finite number"));
  EXPECT_TRUE(contains(error_of([&] { read_text_matrix(write_file("o.csv", "1 1e999\n")); }),
                       "o.csv:1: '1e999' in column 2, expected a finite number"));
}

TEST_F(TextMatrixTest, EmptyCellIsAnError) {
  EXPECT_TRUE(contains(error_of([&] { read_text_matrix(write_file("e.csv", "1,2,3\n4,,6\n")); }),
                       "e.csv:2: empty cell (column 2)"));
  EXPECT_TRUE(contains(error_of([&] { read_text_matrix(write_file("t.csv", "1,2,3\n4,5,\n")); }),
                       "t.csv:2: empty cell (column 3)"));
}

TEST_F(TextMatrixTest, MissingFile) {
  const std::string p = path("nope.csv");
  EXPECT_TRUE(contains(error_of([&] { read_text_matrix(p); }), "nope.csv: file not found"));
}

TEST_F(TextMatrixTest, NoNumbers) {
  EXPECT_TRUE(contains(error_of([&] { read_text_matrix(write_file("h.csv", "# only\nx,y\n\n")); }),
                       "h.csv: no numbers found"));
  EXPECT_TRUE(contains(error_of([&] { read_text_matrix(write_file("z.csv", "")); }), "z.csv: no numbers found"));
}

TEST_F(TextMatrixTest, NumbersAreReadWithoutLocale) {
  const Matrix<double> m = read_text_matrix(write_file("p.txt", "0.1 1E3 -2.5e-3 .5\n"));
  EXPECT_EQ(m.values, (std::vector<double>{0.1, 1000, -0.0025, 0.5}));
  EXPECT_TRUE(contains(error_of([&] { read_text_matrix(write_file("c.txt", "1 2\n1 2,5.5.5\n")); }),
                       "c.txt:2: '5.5.5' is not a number (column 3)"));
  EXPECT_TRUE(contains(error_of([&] { read_text_matrix(write_file("s.txt", "1\n+-2\n")); }),
                       "s.txt:2: '+-2' is not a number (column 1)"));
}

}  // namespace
}  // namespace seqmatchnet
