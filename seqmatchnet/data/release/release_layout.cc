#include "seqmatchnet/data/release/release_layout.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <unordered_map>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/data/release/db_struct.h"

namespace seqmatchnet {

namespace fs = std::filesystem;

namespace {

// A names file: line k names row k of the traversal's descriptor file.
struct NamesFile {
  std::string path;
  int64_t rows = 0;
  std::unordered_map<std::string, int64_t> row_of;
};

NamesFile read_names(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UserError(path + ": file not found");
  NamesFile f;
  f.path = path;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto [it, inserted] = f.row_of.emplace(line, f.rows);
    // A repeated name would make its struct entry ambiguous.
    if (!inserted) {
      throw UserError(path + ":" + std::to_string(f.rows + 1) + ": '" + line + "' is already on line " +
                      std::to_string(it->second + 1) + " (expected one name per descriptor row)");
    }
    ++f.rows;
  }
  if (f.rows == 0) throw UserError(path + ": no image names (expected one per descriptor row)");
  return f;
}

// One traversal as it is being assembled from the structs.
struct TraversalBuilder {
  NamesFile names;
  Matrix<double> positions;           // NaN until a struct names the frame
  std::vector<std::string> filled_by;  // which struct set each frame's position, for messages

  // Rows of `struct_names` (the struct's field `field`), their positions set from `utm`.
  std::vector<int64_t> add(const DbStruct& s, const std::vector<std::string>& struct_names, const Matrix<double>& utm,
                           const char* field) {
    if (positions.empty()) {
      positions = Matrix<double>(names.rows, utm.cols, std::numeric_limits<double>::quiet_NaN());
      filled_by.assign(static_cast<size_t>(names.rows), "");
    }
    if (utm.cols != positions.cols) {
      throw UserError(s.path + ": dbStruct positions have " + std::to_string(utm.cols) + " dims, expected " +
                      std::to_string(positions.cols) + " like " + filled_by_any());
    }
    std::vector<int64_t> rows;
    rows.reserve(struct_names.size());
    for (size_t i = 0; i < struct_names.size(); ++i) {
      const auto it = names.row_of.find(struct_names[i]);
      if (it == names.row_of.end()) {
        throw UserError(s.path + ": dbStruct." + field + "{" + std::to_string(i) + "} '" + struct_names[i] +
                        "' is not in " + names.path);
      }
      const int64_t r = it->second;
      rows.push_back(r);
      set_position(r, utm.row(static_cast<int64_t>(i)), s.path);
    }
    return rows;
  }

 private:
  void set_position(int64_t r, const double* p, const std::string& source) {
    std::string& owner = filled_by[static_cast<size_t>(r)];
    for (int64_t d = 0; d < positions.cols; ++d) {
      double& have = positions(r, d);
      if (owner.empty()) {
        have = p[d];
      } else if (std::abs(have - p[d]) > 1e-6 * std::max(1.0, std::abs(have))) {
        // Overlapping splits must describe a frame alike, or one of the files is not what it seems.
        throw UserError(source + " and " + owner + " disagree on the position of frame " + std::to_string(r) + " of " +
                        names.path + " (" + std::to_string(p[d]) + " vs " + std::to_string(have) + ")");
      }
    }
    owner = source;
  }
  std::string filled_by_any() const {
    for (const std::string& s : filled_by) {
      if (!s.empty()) return s;
    }
    return "the other struct files";
  }
};

Matrix<int64_t> read_bounds(const std::string& path, int64_t rows, const std::string& names_path) {
  if (path.empty()) return {};
  const Matrix<int64_t> b = read_seq_bounds_matrix(path);
  if (b.rows != rows || b.cols != 2) {
    throw UserError(path + ": [" + std::to_string(b.rows) + ", " + std::to_string(b.cols) + "] bounds, expected [" +
                    std::to_string(rows) + ", 2] (one 'start end' per line of " + names_path + ")");
  }
  for (int64_t i = 0; i < rows; ++i) {
    if (!(b(i, 0) <= i && i < b(i, 1) && b(i, 1) <= rows)) {
      throw UserError(path + ": line " + std::to_string(i + 1) + " is '" + std::to_string(b(i, 0)) + " " +
                      std::to_string(b(i, 1)) + "', expected start <= " + std::to_string(i) + " < end <= " +
                      std::to_string(rows) + " (end is exclusive)");
    }
  }
  return b;
}

}  // namespace

FrameRanges to_frame_ranges(std::vector<int64_t> frames) {
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  FrameRanges out;
  for (const int64_t f : frames) {
    if (!out.empty() && out.back().second == f) {
      ++out.back().second;
    } else {
      out.emplace_back(f, f + 1);
    }
  }
  return out;
}

ResolvedRelease resolve_release(const std::string& root, const std::string& dataset,
                                const std::string& descriptors_subfolder) {
  ResolvedRelease out;
  out.preset = find_release_preset(dataset);
  const fs::path structs = fs::path(root) / "structFiles";
  if (!fs::is_directory(structs)) {
    throw UserError(structs.string() + ": folder not found (expected the authors' release: ROOT/structFiles and "
                    "ROOT/descData)");
  }
  out.reference.files = release_traversal_paths(root, out.preset, descriptors_subfolder, false);
  out.query.files = release_traversal_paths(root, out.preset, descriptors_subfolder, true);
  TraversalBuilder reference{read_names(out.reference.files.names), {}, {}};
  TraversalBuilder query{read_names(out.query.files.names), {}, {}};

  std::map<std::string, DbStruct> read;  // val and test are often one file: read it once
  const auto split_of = [&](const std::string& file) {
    ResolvedReleaseSplit split;
    split.struct_file = (structs / file).string();
    auto it = read.find(split.struct_file);
    if (it == read.end()) it = read.emplace(split.struct_file, read_db_struct(split.struct_file)).first;
    const DbStruct& s = it->second;
    split.reference = to_frame_ranges(reference.add(s, s.db_image_fns, s.utm_db, "dbImageFns"));
    split.query = to_frame_ranges(query.add(s, s.q_image_fns, s.utm_q, "qImageFns"));
    return split;
  };
  out.train = split_of(out.preset.train_struct);
  out.val = split_of(out.preset.val_struct);
  out.test = split_of(out.preset.test_struct);

  if (out.preset.split_kind == ReleaseSplitKind::kWholeCity) {
    // The release trains on one city and tests on another: a city is one split of all its frames.
    for (const auto& [t, ranges] : {std::pair{&reference, out.train.reference}, {&query, out.train.query}}) {
      const FrameRanges all = {{0, t->names.rows}};
      if (ranges != all) {
        int64_t named = 0;
        for (const auto& [b, e] : ranges) named += e - b;
        throw UserError(out.train.struct_file + ": names " + std::to_string(named) + " of the " +
                        std::to_string(t->names.rows) + " frames of " + t->names.path +
                        ", expected every frame (an MSLS city is one split)");
      }
    }
  }

  const DbStruct& train = read.at(out.train.struct_file);
  if (!(train.non_triv_pos_dist_sq_thr > 0 && train.pos_dist_thr > 0)) {
    throw UserError(out.train.struct_file + ": expected positive posDistThr and nonTrivPosDistSqThr, found " +
                    std::to_string(train.pos_dist_thr) + " and " + std::to_string(train.non_triv_pos_dist_sq_thr));
  }
  out.train_positive = std::sqrt(train.non_triv_pos_dist_sq_thr);
  out.train_negative = train.pos_dist_thr;
  out.eval_radius = out.preset.paper_eval_radius;

  out.reference.rows = reference.names.rows;
  out.query.rows = query.names.rows;
  out.reference.positions = std::move(reference.positions);
  out.query.positions = std::move(query.positions);
  out.reference.seq_bounds = read_bounds(out.reference.files.seq_bounds, out.reference.rows, out.reference.files.names);
  out.query.seq_bounds = read_bounds(out.query.files.seq_bounds, out.query.rows, out.query.files.names);
  return out;
}

}  // namespace seqmatchnet
