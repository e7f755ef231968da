// read_db_struct on small MAT-files written here with matio: the forms the reader accepts
// beyond the released files (char-matrix name lists, double counts) and each kind of mistake.

#include <gtest/gtest.h>
#include <matio.h>

#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "seqmatchnet/data/release/db_struct.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

using test::contains;
using test::error_of;

matvar_t* text(const std::string& s) {
  size_t dims[2] = {1, s.size()};
  return Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT8, 2, dims, const_cast<char*>(s.data()), 0);
}

matvar_t* number(double v) {
  size_t dims[2] = {1, 1};
  return Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &v, 0);
}

matvar_t* matrix(size_t rows, size_t cols, std::vector<double> column_major) {
  size_t dims[2] = {rows, cols};
  return Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, column_major.data(), 0);
}

matvar_t* name_cell(const std::vector<std::string>& names) {
  size_t dims[2] = {names.size(), 1};
  matvar_t* cell = Mat_VarCreate(nullptr, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0);
  for (size_t i = 0; i < names.size(); ++i) Mat_VarSetCell(cell, static_cast<int>(i), text(names[i]));
  return cell;
}

// Names as a blank-padded char matrix, one per row (column-major, as MATLAB stores it).
matvar_t* name_matrix(const std::vector<std::string>& names, size_t width) {
  std::vector<char> data(names.size() * width, ' ');
  for (size_t r = 0; r < names.size(); ++r) {
    for (size_t c = 0; c < names[r].size(); ++c) data[r + c * names.size()] = names[r][c];
  }
  size_t dims[2] = {names.size(), width};
  return Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT8, 2, dims, data.data(), 0);
}

using Fields = std::vector<std::pair<std::string, matvar_t*>>;

// A valid struct of 2 reference and 3 query images with 2-D positions.
Fields valid_fields() {
  return {{"whichSet", text("test")},
          {"dataset", text("tiny")},
          {"dbImageFns", name_cell({"a.png", "b.png"})},
          {"qImageFns", name_cell({"x.png", "y.png", "z.png"})},
          {"numImages", number(2)},
          {"numQueries", number(3)},
          {"posDistThr", number(25)},
          {"posDistSqThr", number(625)},
          {"nonTrivPosDistSqThr", number(100)},
          {"utmDb", matrix(2, 2, {1, 2, 3, 4})},
          {"utmQ", matrix(2, 3, {5, 6, 7, 8, 9, 10})}};
}

class DbStructSynthetic : public test::TempFolderTest {
 protected:
  DbStructSynthetic() : TempFolderTest("seqmatchnet_dbsynth_") {}

  // Writes `fields` as struct `var` into `name` and returns its path.
  std::string write_struct(const std::string& name, Fields fields, const std::string& var = "dbStruct") {
    const std::string p = path(name);
    mat_t* mat = Mat_CreateVer(p.c_str(), nullptr, MAT_FT_MAT5);
    std::vector<const char*> names;
    for (const auto& f : fields) names.push_back(f.first.c_str());
    size_t dims[2] = {1, 1};
    matvar_t* s = Mat_VarCreateStruct(var.c_str(), 2, dims, names.data(), static_cast<unsigned>(names.size()));
    for (const auto& [field, value] : fields) Mat_VarSetStructFieldByName(s, field.c_str(), 0, value);
    Mat_VarWrite(mat, s, MAT_COMPRESSION_NONE);
    Mat_VarFree(s);
    Mat_Close(mat);
    return p;
  }

  // The error of reading a valid struct after `change` was applied to its fields.
  std::string error_with(const std::function<void(Fields&)>& change) {
    Fields f = valid_fields();
    change(f);
    const std::string p = write_struct("bad.db", f);
    const std::string e = error_of([&] { read_db_struct(p); });
    EXPECT_TRUE(contains(e, p));
    return e;
  }

  static void replace(Fields& f, const std::string& name, matvar_t* value) {
    for (auto& [field, v] : f) {
      if (field == name) {
        Mat_VarFree(v);
        v = value;
      }
    }
  }
};

TEST_F(DbStructSynthetic, ValidStructReadsAndTransposesPositions) {
  const DbStruct s = read_db_struct(write_struct("ok.db", valid_fields()));
  EXPECT_EQ(s.which_set, "test");
  EXPECT_EQ(s.db_image_fns, (std::vector<std::string>{"a.png", "b.png"}));
  EXPECT_EQ(s.num_queries, 3);
  EXPECT_DOUBLE_EQ(s.pos_dist_thr, 25);
  ASSERT_EQ(s.utm_q.rows, 3);
  ASSERT_EQ(s.utm_q.cols, 2);
  EXPECT_EQ(s.utm_q(1, 0), 7);  // file column 1 = image 1
  EXPECT_EQ(s.utm_q(1, 1), 8);
}

TEST_F(DbStructSynthetic, NamesMayBeACharMatrix) {
  Fields f = valid_fields();
  replace(f, "qImageFns", name_matrix({"x.png", "yy.png", "z.png"}, 8));
  const DbStruct s = read_db_struct(write_struct("chars.db", f));
  EXPECT_EQ(s.q_image_fns, (std::vector<std::string>{"x.png", "yy.png", "z.png"}));
}

TEST_F(DbStructSynthetic, NoDbStructVariable) {
  const std::string p = write_struct("other.db", valid_fields(), "otherStruct");
  EXPECT_TRUE(contains(error_of([&] { read_db_struct(p); }), "no variable 'dbStruct'"));
}

TEST_F(DbStructSynthetic, MissingField) {
  const std::string e = error_with([](Fields& f) {
    Mat_VarFree(f.back().second);
    f.pop_back();  // utmQ
  });
  EXPECT_TRUE(contains(e, "dbStruct has no field 'utmQ'"));
}

TEST_F(DbStructSynthetic, PositionsOfTheWrongShape) {
  const std::string e = error_with([](Fields& f) { replace(f, "utmDb", matrix(3, 3, std::vector<double>(9, 0))); });
  EXPECT_TRUE(contains(e, "dbStruct.utmDb is [3, 3], expected [dims, numImages] = [1..3, 2]"));
}

TEST_F(DbStructSynthetic, NameCountDiffersFromNumImages) {
  const std::string e = error_with([](Fields& f) { replace(f, "numImages", number(5)); });
  EXPECT_TRUE(contains(e, "dbStruct.dbImageFns has 2 names, expected numImages = 5"));
}

TEST_F(DbStructSynthetic, WrongTypes) {
  EXPECT_TRUE(contains(error_with([](Fields& f) { replace(f, "posDistThr", text("25")); }),
                       "dbStruct.posDistThr is not numeric"));
  EXPECT_TRUE(contains(error_with([](Fields& f) { replace(f, "dbImageFns", number(1)); }),
                       "dbStruct.dbImageFns is neither a cell array nor a char matrix"));
  EXPECT_TRUE(contains(error_with([](Fields& f) { replace(f, "numQueries", number(2.5)); }),
                       "dbStruct.numQueries is 2.5"));
}

}  // namespace
}  // namespace seqmatchnet
