#include "seqmatchnet/data/release/db_struct.h"

#include <matio.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

namespace {

// matio reports problems by printing them; every failure here becomes a UserError instead, so
// its log goes nowhere (installed once, process-wide: nothing else in the program uses matio).
void silence_matio() {
  static std::once_flag once;
  std::call_once(once, [] { Mat_LogInitFunc("seqmatchnet", [](int, char*) {}); });
}

struct MatCloser {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string dims_text(const matvar_t* v) {
  std::string s = "[";
  for (int d = 0; d < v->rank; ++d) s += (d ? ", " : "") + std::to_string(v->dims[d]);
  return s + "]";
}

// Reads a struct field; `field` is "dbStruct.<name>" in messages.
class FieldReader {
 public:
  FieldReader(std::string path, matvar_t* db) : path_(std::move(path)), db_(db) {}

  const matvar_t* get(const char* name) const {
    matvar_t* v = Mat_VarGetStructFieldByName(db_, name, 0);
    if (v == nullptr) fail("dbStruct has no field '" + std::string(name) + "'");
    if (v->rank != 2) fail(field(name) + " is " + dims_text(v) + ", expected a 2-D array");
    return v;
  }

  [[noreturn]] void fail(const std::string& what) const { throw UserError(path_ + ": " + what); }
  static std::string field(const char* name) { return std::string("dbStruct.") + name; }

  // Numeric array of any real class, as doubles in the file's (column-major) order.
  std::vector<double> numbers(const char* name) const {
    const matvar_t* v = get(name);
    const size_t n = v->dims[0] * v->dims[1];
    if (v->isComplex) fail(field(name) + " is complex, expected real numbers");
    std::vector<double> out(n);
    if (n > 0 && v->data == nullptr) fail(field(name) + " has no data");
    for (size_t i = 0; i < n; ++i) {
      switch (v->class_type) {
        case MAT_C_DOUBLE: out[i] = static_cast<const double*>(v->data)[i]; break;
        case MAT_C_SINGLE: out[i] = static_cast<const float*>(v->data)[i]; break;
        case MAT_C_INT8: out[i] = static_cast<const int8_t*>(v->data)[i]; break;
        case MAT_C_UINT8: out[i] = static_cast<const uint8_t*>(v->data)[i]; break;
        case MAT_C_INT16: out[i] = static_cast<const int16_t*>(v->data)[i]; break;
        case MAT_C_UINT16: out[i] = static_cast<const uint16_t*>(v->data)[i]; break;
        case MAT_C_INT32: out[i] = static_cast<const int32_t*>(v->data)[i]; break;
        case MAT_C_UINT32: out[i] = static_cast<const uint32_t*>(v->data)[i]; break;
        case MAT_C_INT64: out[i] = static_cast<double>(static_cast<const int64_t*>(v->data)[i]); break;
        case MAT_C_UINT64: out[i] = static_cast<double>(static_cast<const uint64_t*>(v->data)[i]); break;
        default: fail(field(name) + " is not numeric (MATLAB class " + std::to_string(v->class_type) + ")");
      }
    }
    return out;
  }

  double scalar(const char* name) const {
    const std::vector<double> v = numbers(name);
    if (v.size() != 1) fail(field(name) + " has " + std::to_string(v.size()) + " values, expected one number");
    return v[0];
  }

  int64_t count(const char* name) const {
    const double v = scalar(name);
    if (!(v >= 0 && v == static_cast<double>(static_cast<int64_t>(v)))) {
      fail(field(name) + " is " + number_text(v) + ", expected a count (an integer >= 0)");
    }
    return static_cast<int64_t>(v);
  }

  // A char array as one string per row, trailing blanks (MATLAB's padding) removed.
  std::vector<std::string> char_rows(const matvar_t* v, const std::string& what) const {
    if (v->class_type != MAT_C_CHAR) fail(what + " is not text");
    const size_t rows = v->dims[0], cols = v->dims[1];
    size_t width = 0;  // bytes per character
    switch (v->data_type) {
      case MAT_T_UTF8: case MAT_T_UINT8: case MAT_T_INT8: width = 1; break;
      case MAT_T_UTF16: case MAT_T_UINT16: case MAT_T_INT16: width = 2; break;
      default: fail(what + ": unsupported character encoding (MAT data type " + std::to_string(v->data_type) + ")");
    }
    if (rows * cols > 0 && v->data == nullptr) fail(what + " has no data");
    std::vector<std::string> out(rows);
    for (size_t r = 0; r < rows; ++r) {
      for (size_t c = 0; c < cols; ++c) {
        const size_t i = r + c * rows;  // column-major
        const unsigned code = width == 1 ? static_cast<const uint8_t*>(v->data)[i] : static_cast<const uint16_t*>(v->data)[i];
        append_utf8(out[r], code, width);
      }
      out[r].erase(out[r].find_last_not_of(' ') + 1);
    }
    return out;
  }

  std::string text(const char* name) const {
    const matvar_t* v = get(name);
    if (v->dims[0] * v->dims[1] == 0) return "";
    const std::vector<std::string> rows = char_rows(v, field(name));
    if (rows.size() != 1) fail(field(name) + " is " + dims_text(v) + ", expected one line of text");
    return rows[0];
  }

  // A list of names: a cell vector of char rows, or a char matrix with one name per row.
  std::vector<std::string> names(const char* name) const {
    const matvar_t* v = get(name);
    if (v->class_type == MAT_C_CHAR) return char_rows(v, field(name));
    if (v->class_type != MAT_C_CELL) fail(field(name) + " is neither a cell array nor a char matrix of names");
    if (v->dims[0] != 1 && v->dims[1] != 1 && v->dims[0] * v->dims[1] != 0) {
      fail(field(name) + " is " + dims_text(v) + ", expected a cell vector of names");
    }
    const size_t n = v->dims[0] * v->dims[1];
    std::vector<std::string> out(n);
    for (size_t i = 0; i < n; ++i) {
      matvar_t* cell = Mat_VarGetCell(const_cast<matvar_t*>(v), static_cast<int>(i));
      const std::string what = field(name) + "{" + std::to_string(i) + "}";
      if (cell == nullptr) fail(what + " is missing");
      if (cell->rank != 2 || cell->dims[0] * cell->dims[1] == 0) continue;  // '' is an empty name
      const std::vector<std::string> rows = char_rows(cell, what);
      if (rows.size() != 1) fail(what + " is " + dims_text(cell) + ", expected one name");
      out[i] = rows[0];
    }
    return out;
  }

  // [dims, n] in the file -> [n, dims]: one row per image.
  Matrix<double> positions(const char* name, int64_t n, const char* count_name) const {
    const matvar_t* v = get(name);
    const std::vector<double> values = numbers(name);
    const auto dims = static_cast<int64_t>(v->dims[0]);
    if (static_cast<int64_t>(v->dims[1]) != n || dims < 1 || dims > 3) {
      fail(field(name) + " is " + dims_text(v) + ", expected [dims, " + count_name + "] = [1..3, " + std::to_string(n) + "]");
    }
    Matrix<double> out(n, dims);
    for (int64_t i = 0; i < n; ++i) {
      for (int64_t d = 0; d < dims; ++d) out(i, d) = values[static_cast<size_t>(i * dims + d)];
    }
    return out;
  }

 private:
  static void append_utf8(std::string& s, unsigned code, size_t width) {
    if (width == 1 || code < 0x80) {
      s += static_cast<char>(code);
    } else if (code < 0x800) {
      s += static_cast<char>(0xC0 | (code >> 6));
      s += static_cast<char>(0x80 | (code & 0x3F));
    } else {
      s += static_cast<char>(0xE0 | (code >> 12));
      s += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
      s += static_cast<char>(0x80 | (code & 0x3F));
    }
  }

  std::string path_;
  matvar_t* db_;
};

void require_count(const FieldReader& r, size_t have, int64_t expected, const char* list, const char* count) {
  if (static_cast<int64_t>(have) != expected) {
    r.fail(FieldReader::field(list) + " has " + std::to_string(have) + " names, expected " + count + " = " +
           std::to_string(expected));
  }
}

}  // namespace

DbStruct read_db_struct(const std::string& path) {
  const std::string expected = " (expected the authors' .db struct file)";
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw UserError(path + ": file not found");
  if (std::filesystem::is_directory(path, ec)) throw UserError(path + ": is a folder" + expected);
  silence_matio();
  const std::unique_ptr<mat_t, MatCloser> file(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (!file) throw UserError(path + ": not a MATLAB MAT-file" + expected);
  const std::unique_ptr<matvar_t, VarFreer> db(Mat_VarRead(file.get(), "dbStruct"));
  if (!db) throw UserError(path + ": no variable 'dbStruct' or it cannot be read" + expected);
  if (db->class_type != MAT_C_STRUCT || db->rank != 2 || db->dims[0] * db->dims[1] != 1) {
    throw UserError(path + ": dbStruct is not a 1x1 struct" + expected);
  }

  const FieldReader r(path, db.get());
  DbStruct s;
  s.path = path;
  s.which_set = r.text("whichSet");
  s.dataset = r.text("dataset");
  s.db_image_fns = r.names("dbImageFns");
  s.q_image_fns = r.names("qImageFns");
  s.num_images = r.count("numImages");
  s.num_queries = r.count("numQueries");
  s.pos_dist_thr = r.scalar("posDistThr");
  s.pos_dist_sq_thr = r.scalar("posDistSqThr");
  s.non_triv_pos_dist_sq_thr = r.scalar("nonTrivPosDistSqThr");
  require_count(r, s.db_image_fns.size(), s.num_images, "dbImageFns", "numImages");
  require_count(r, s.q_image_fns.size(), s.num_queries, "qImageFns", "numQueries");
  s.utm_db = r.positions("utmDb", s.num_images, "numImages");
  s.utm_q = r.positions("utmQ", s.num_queries, "numQueries");
  return s;
}

}  // namespace seqmatchnet
