#include "seqmatchnet/localize/map_bundle.h"

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/sha256.h"
#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/data/io/tensor_io.h"
#include "seqmatchnet/data/traversal.h"
#include "seqmatchnet/localize/frame_names.h"
#include "seqmatchnet/localize/map_report.h"

namespace seqmatchnet {

namespace fs = std::filesystem;

namespace {

constexpr const char* kManifest = "manifest.json";

std::string folder_text(const std::string& dir) {
  return !dir.empty() && dir.back() == '/' ? dir : dir + "/";
}

std::string join(const std::string& dir, const std::string& name) { return (fs::path(dir) / name).string(); }

std::string shape_text(const torch::Tensor& t) {
  std::string s = "[";
  for (int64_t d = 0; d < t.dim(); ++d) s += (d ? ", " : "") + std::to_string(t.size(d));
  return s + "]";
}

void require_shape(const std::string& file, const torch::Tensor& t, int64_t rows, int64_t cols, const std::string& what) {
  if (t.dim() != 2 || t.size(0) != rows || t.size(1) != cols) {
    throw UserError(fmt::format("{} is {}, expected {} = [{}, {}] (manifest.json)", file, shape_text(t), what, rows, cols));
  }
}

torch::Tensor double_tensor(const Matrix<double>& m) {
  return torch::from_blob(const_cast<double*>(m.values.data()), {m.rows, m.cols}, torch::kFloat64).clone();
}

torch::Tensor int64_tensor(const Matrix<int64_t>& m) {
  return torch::from_blob(const_cast<int64_t*>(m.values.data()), {m.rows, m.cols}, torch::kLong).clone();
}

// The files of `contents` that the manifest must list, by what it says the map has.
std::vector<std::string> expected_files(const MapManifest& m) {
  std::vector<std::string> files = {"descriptors.npy", "positions.npy", "names.txt", "seq_bounds.npy", "report.html"};
  if (m.model != MapModelKind::kNone) files.push_back("model.pt");
  if (m.utm_zone != 0) files.push_back("latlon.npy");
  if (m.has_timestamps) files.push_back("timestamps.npy");
  return files;
}

// A name beside `dir` that nothing else uses: "<dir>.<tag>-<random>".
std::string sibling_name(const std::string& dir, const char* tag) {
  std::random_device device;
  const fs::path target = fs::path(dir).lexically_normal();
  const fs::path base = target.has_filename() ? target : target.parent_path();
  for (int attempt = 0;; ++attempt) {
    const fs::path candidate = base.parent_path() / fmt::format(".{}.{}-{:08x}", base.filename().string(), tag, device());
    if (!fs::exists(candidate) || attempt > 100) return candidate.string();
  }
}

}  // namespace

LoadedMap load_map(const std::string& dir) {
  const std::string shown = folder_text(dir);
  if (!fs::is_directory(dir)) {
    throw UserError(fs::exists(dir) ? dir + ": is a file, expected a map bundle folder" : shown + ": map not found");
  }
  const std::string manifest_file = join(dir, kManifest);
  if (!fs::is_regular_file(manifest_file)) {
    throw UserError(shown + ": no manifest.json (expected a map bundle written by `seqmatchnet map`)");
  }
  std::ifstream in(manifest_file);
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json parsed = nlohmann::json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
  if (parsed.is_discarded()) throw UserError(shown + "manifest.json: damaged: not valid JSON");
  LoadedMap map;
  map.dir = dir;
  map.manifest = MapManifest::from_json(parsed, shown + "manifest.json");
  const MapManifest& m = map.manifest;
  for (const std::string& name : expected_files(m)) {
    if (!m.files.count(name)) throw UserError(shown + "manifest.json: files: expected an entry for " + name);
  }
  for (const auto& [name, digest] : m.files) {
    const std::string file = join(dir, name);
    if (!fs::is_regular_file(file)) throw UserError(shown + name + ": missing (the manifest lists it)");
    if (sha256_file(file) != digest) throw UserError(shown + name + ": damaged: its SHA-256 is not the manifest's");
  }
  const int64_t n = m.frames;
  map.descriptors = read_descriptor_tensor(join(dir, "descriptors.npy"));
  require_shape(shown + "descriptors.npy", map.descriptors, n, m.dim, "[frames, dim]");
  map.positions = double_tensor(read_position_matrix(join(dir, "positions.npy")));
  require_shape(shown + "positions.npy", map.positions, n, m.position_dims, "[frames, position_dims]");
  map.seq_bounds = int64_tensor(read_seq_bounds_matrix(join(dir, "seq_bounds.npy")));
  require_shape(shown + "seq_bounds.npy", map.seq_bounds, n, 2, "[frames, 2]");
  if (m.utm_zone != 0) {
    map.latlon = double_tensor(read_position_matrix(join(dir, "latlon.npy")));
    require_shape(shown + "latlon.npy", map.latlon, n, 2, "[frames, 2]");
  }
  if (m.has_timestamps) {
    const torch::Tensor t = double_tensor(read_position_matrix(join(dir, "timestamps.npy")));
    require_shape(shown + "timestamps.npy", t, n, 1, "[frames, 1]");
    map.timestamps = t.select(1, 0).contiguous();
  }
  map.names = read_frame_names(join(dir, "names.txt"), n, "the map (manifest.json)");
  if (m.model != MapModelKind::kNone) {
    map.model_path = join(dir, "model.pt");
    if (m.files.at("model.pt") != m.model_sha256) throw UserError(shown + "manifest.json: model.sha256 is not files' model.pt");
  }
  spdlog::debug("{}: map of {} frames, {}-D, model {}, verified", shown, n, m.dim, choice_name(m.model));
  return map;
}

MapStaging::MapStaging(const std::string& dir, bool overwrite) : dir_(dir) {
  const std::string shown = folder_text(dir);
  if (fs::exists(dir)) {
    if (!fs::is_directory(dir)) throw UserError(dir + ": is a file, expected a folder for the map");
    const bool empty = fs::is_empty(dir);
    if (!empty && !fs::is_regular_file(join(dir, kManifest))) {
      throw UserError(shown + ": exists and is not a map bundle (expected a new folder or an earlier map)");
    }
    if (!empty && !overwrite) throw UserError(shown + ": holds a map already (give --overwrite to replace it)");
  }
  const fs::path parent = fs::path(dir).lexically_normal().parent_path();
  std::error_code error;
  if (!parent.empty()) fs::create_directories(parent, error);
  staging_ = sibling_name(dir, "partial");
  if (!fs::create_directory(staging_, error)) throw write_error(staging_, error.value());
}

MapStaging::~MapStaging() {
  if (committed_) return;
  std::error_code ignored;
  fs::remove_all(staging_, ignored);
}

std::string MapStaging::path(const std::string& name) const { return join(staging_, name); }

LoadedMap MapStaging::staged(MapContents contents) const {
  LoadedMap map;
  static_cast<MapContents&>(map) = std::move(contents);
  map.dir = staging_;
  if (map.manifest.model != MapModelKind::kNone) map.model_path = path("model.pt");
  return map;
}

MapManifest MapStaging::commit(MapContents c) {
  MapManifest& m = c.manifest;
  const int64_t n = c.descriptors.size(0);
  m.frames = n;
  m.dim = c.descriptors.size(1);
  m.position_dims = c.positions.size(1);
  m.has_timestamps = c.timestamps.defined();
  write_tensor(path("descriptors.npy"), c.descriptors.to(torch::kFloat32).contiguous());
  write_tensor(path("positions.npy"), c.positions.to(torch::kFloat64).contiguous());
  write_tensor(path("seq_bounds.npy"), c.seq_bounds.to(torch::kLong).contiguous());
  if (m.utm_zone != 0) write_tensor(path("latlon.npy"), c.latlon.to(torch::kFloat64).contiguous());
  if (m.has_timestamps) write_tensor(path("timestamps.npy"), c.timestamps.to(torch::kFloat64).reshape({n, 1}).contiguous());
  std::string names;
  for (const std::string& name : c.names) {
    if (name.find('\n') != std::string::npos) throw UserError("frame name '" + name + "': a name cannot hold a newline");
    names += name + "\n";
  }
  write_text_file(path("names.txt"), names);
  write_map_report(path("report.html"), m, staging_);
  m.files.clear();
  for (const std::string& name : expected_files(m)) m.files[name] = sha256_file(path(name));
  if (m.model != MapModelKind::kNone) m.model_sha256 = m.files.at("model.pt");
  write_text_file(path(kManifest), m.to_json().dump(2) + "\n");

  // The earlier map (if any) is moved aside, the new one renamed into place, the old removed.
  std::error_code error;
  std::string aside;
  if (fs::exists(dir_)) {
    aside = sibling_name(dir_, "old");
    fs::rename(dir_, aside, error);
    if (error) throw write_error(dir_, error.value());
  }
  fs::rename(staging_, fs::path(dir_).lexically_normal(), error);
  if (error) {
    const int code = error.value();
    std::error_code ignored;
    if (!aside.empty()) fs::rename(aside, dir_, ignored);
    throw write_error(dir_, code);
  }
  committed_ = true;
  if (!aside.empty()) fs::remove_all(aside, error);
  return m;
}

}  // namespace seqmatchnet
