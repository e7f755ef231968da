#include "seqmatchnet/data/release/db_writer.h"

#include <matio.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/io/format_text.h"

namespace seqmatchnet {

namespace fs = std::filesystem;

namespace {

// matio reports problems by printing them; its return codes become UserErrors here instead
// (the same quiet handler db_struct.cc installs; installing it twice is harmless).
void silence_matio() {
  static std::once_flag once;
  std::call_once(once, [] { Mat_LogInitFunc("seqmatchnet", [](int, char*) {}); });
}

struct VarFreer {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using Var = std::unique_ptr<matvar_t, VarFreer>;

// UTF-8 to UTF-16 code units; false for bytes that are not UTF-8 or a character beyond U+FFFF
// (which read_db_struct could not give back).
bool utf16_of(const std::string& text, std::vector<uint16_t>* out) {
  for (size_t i = 0; i < text.size();) {
    const auto byte = static_cast<unsigned char>(text[i]);
    unsigned code = 0;
    size_t extra = 0;
    if (byte < 0x80) code = byte;
    else if ((byte & 0xE0) == 0xC0) code = byte & 0x1F, extra = 1;
    else if ((byte & 0xF0) == 0xE0) code = byte & 0x0F, extra = 2;
    else return false;
    if (i + extra >= text.size() && extra > 0) return false;  // cut short
    for (size_t k = 1; k <= extra; ++k) {
      const auto next = static_cast<unsigned char>(text[i + k]);
      if ((next & 0xC0) != 0x80) return false;
      code = code << 6 | (next & 0x3F);
    }
    if ((extra == 1 && code < 0x80) || (extra == 2 && (code < 0x800 || (code >= 0xD800 && code <= 0xDFFF)))) return false;
    out->push_back(static_cast<uint16_t>(code));
    i += extra + 1;
  }
  return true;
}

// A 1 x n char row: miUTF8 when ASCII (one byte per character, so its dims are its length), miUTF16 otherwise.
Var char_row(const std::string& text, const std::string& path, const std::string& field) {
  bool ascii = true;
  for (const char c : text) ascii = ascii && static_cast<unsigned char>(c) < 0x80;
  if (ascii) {
    size_t dims[2] = {1, text.size()};
    return Var(Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UTF8, 2, dims, const_cast<char*>(text.data()), 0));
  }
  std::vector<uint16_t> units;
  if (!utf16_of(text, &units)) {
    throw UserError(path + ": " + field + " is not UTF-8 text (or holds a character beyond U+FFFF)");
  }
  size_t dims[2] = {1, units.size()};
  return Var(Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UTF16, 2, dims, units.data(), 0));
}

Var scalar(double v) {
  size_t dims[2] = {1, 1};
  return Var(Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &v, 0));
}

Var name_cell(const std::vector<std::string>& names, const std::string& path, const std::string& field) {
  size_t dims[2] = {names.size(), 1};
  Var cell(Mat_VarCreate(nullptr, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0));
  for (size_t i = 0; i < names.size(); ++i) {
    Var name = char_row(names[i], path, field + "{" + std::to_string(i) + "}");
    Mat_VarSetCell(cell.get(), static_cast<int>(i), name.release());
  }
  return cell;
}

// [n, dims] rows -> a [dims, n] double matrix: the same memory, read column-major.
Var positions(const Matrix<double>& m, size_t names, const std::string& path, const std::string& field,
              const char* list) {
  if (static_cast<size_t>(m.rows) != names || m.cols < 1 || m.cols > 3) {
    throw UserError(path + ": " + field + " is [" + std::to_string(m.rows) + ", " + std::to_string(m.cols) + "], expected " +
                    std::to_string(names) + " rows (one per " + list + " name) of 1 to 3 coordinates");
  }
  size_t dims[2] = {static_cast<size_t>(m.cols), static_cast<size_t>(m.rows)};
  return Var(Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(m.values.data()), 0));
}

// "r/" for messages: a folder reads as one.
std::string folder_text(const std::string& dir) { return !dir.empty() && dir.back() == '/' ? dir : dir + "/"; }

// "32N": a UTM zone and its hemisphere.
std::string zone_code(const TraversalFolder& t) { return std::to_string(t.zone) + (t.north ? "N" : "S"); }

std::string zone_text(const TraversalFolder& t) {
  return t.projected ? "UTM zone " + zone_code(t) : "x, y metres without projection";
}

void check_radius(double v, const char* name) {
  if (!(std::isfinite(v) && v > 0)) throw UserError(std::string(name) + " is " + number_text(v) + ", expected a radius > 0 in metres");
}

std::string lines_of(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

std::string bounds_text(const std::vector<std::pair<int64_t, int64_t>>& bounds) {
  std::string text;
  for (const auto& [start, end] : bounds) text += std::to_string(start) + " " + std::to_string(end) + "\n";
  return text;
}

void create_folder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw UserError(dir.string() + ": cannot create the folder: " + ec.message());
}

}  // namespace

void write_db_struct(const std::string& path, const DbStruct& db) {
  silence_matio();
  if (db.num_images != static_cast<int64_t>(db.db_image_fns.size()) ||
      db.num_queries != static_cast<int64_t>(db.q_image_fns.size())) {
    throw UserError(path + ": dbStruct has numImages " + std::to_string(db.num_images) + " and numQueries " +
                    std::to_string(db.num_queries) + " for " + std::to_string(db.db_image_fns.size()) + " and " +
                    std::to_string(db.q_image_fns.size()) + " names");
  }
  const char* fields[] = {"whichSet",   "dataset",    "dbImageFns",   "qImageFns",          "numImages", "numQueries",
                          "posDistThr", "posDistSqThr", "nonTrivPosDistSqThr", "utmDb",   "utmQ"};
  size_t dims[2] = {1, 1};
  Var s(Mat_VarCreateStruct("dbStruct", 2, dims, fields, sizeof fields / sizeof fields[0]));
  if (!s) throw std::bad_alloc();
  const auto set = [&](const char* name, Var value) {
    if (!value) throw std::bad_alloc();
    Mat_VarSetStructFieldByName(s.get(), name, 0, value.release());
  };
  set("whichSet", char_row(db.which_set, path, "dbStruct.whichSet"));
  set("dataset", char_row(db.dataset, path, "dbStruct.dataset"));
  set("dbImageFns", name_cell(db.db_image_fns, path, "dbStruct.dbImageFns"));
  set("qImageFns", name_cell(db.q_image_fns, path, "dbStruct.qImageFns"));
  set("numImages", scalar(static_cast<double>(db.num_images)));
  set("numQueries", scalar(static_cast<double>(db.num_queries)));
  set("posDistThr", scalar(db.pos_dist_thr));
  set("posDistSqThr", scalar(db.pos_dist_sq_thr));
  set("nonTrivPosDistSqThr", scalar(db.non_triv_pos_dist_sq_thr));
  set("utmDb", positions(db.utm_db, db.db_image_fns.size(), path, "dbStruct.utmDb", "reference"));
  set("utmQ", positions(db.utm_q, db.q_image_fns.size(), path, "dbStruct.utmQ", "query"));

  write_atomically(path, [&](const std::string& temporary) {
    mat_t* file = Mat_CreateVer(temporary.c_str(), nullptr, MAT_FT_MAT5);
    if (file == nullptr) throw UserError(path + ": cannot write: matio cannot create the MAT-file");
    const int written = Mat_VarWrite(file, s.get(), MAT_COMPRESSION_NONE);
    const int closed = Mat_Close(file);
    if (written != 0 || closed != 0) throw UserError(path + ": cannot write: matio failed to write dbStruct");
  });
}

DbStruct make_db_struct(const TraversalFolder& reference, const TraversalFolder& query, const std::string& which_set,
                        const std::string& dataset, double eval_radius, double positive_radius) {
  check_radius(eval_radius, "eval_radius");
  check_radius(positive_radius, "positive_radius");
  const bool same = reference.projected == query.projected &&
                    (!reference.projected || (reference.zone == query.zone && reference.north == query.north));
  if (!same) {
    // "UTM zone 33N, expected 32N like r/" when both are UTM; the whole description otherwise.
    const std::string expected = reference.projected && query.projected ? zone_code(reference) : zone_text(reference);
    throw UserError(folder_text(query.dir) + ": " + zone_text(query) + ", expected " + expected + " like " +
                    folder_text(reference.dir) + " (the two traversals of one route must share coordinates)");
  }
  DbStruct db;
  db.which_set = which_set;
  db.dataset = dataset;
  db.db_image_fns = read_traversal_images(reference);
  db.q_image_fns = read_traversal_images(query);
  db.num_images = static_cast<int64_t>(db.db_image_fns.size());
  db.num_queries = static_cast<int64_t>(db.q_image_fns.size());
  db.pos_dist_thr = eval_radius;
  db.pos_dist_sq_thr = eval_radius * eval_radius;
  db.non_triv_pos_dist_sq_thr = positive_radius * positive_radius;
  db.utm_db = read_traversal_positions(reference);
  db.utm_q = read_traversal_positions(query);
  return db;
}

void write_release_side_files(const std::string& out_dir, const std::string& dataset, const TraversalFolder& reference,
                              const TraversalFolder& query) {
  const fs::path names = fs::path(out_dir) / "imageNamesFiles", bounds = fs::path(out_dir) / "seqBoundsFiles";
  create_folder(names);
  create_folder(bounds);
  for (const auto& [role, t] : {std::pair<const char*, const TraversalFolder*>{"database", &reference}, {"query", &query}}) {
    const std::string stem = dataset + "_" + role + "_";
    write_text_file((names / (stem + "imageNames.txt")).string(), lines_of(read_traversal_images(*t)));
    write_text_file((bounds / (stem + "seqBounds.txt")).string(), bounds_text(read_traversal_seq_bounds(*t)));
  }
}

}  // namespace seqmatchnet
