#include "seqmatchnet/data/route/traversal_folder.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/sha256.h"
#include "seqmatchnet/data/io/npy.h"

namespace seqmatchnet {

namespace fs = std::filesystem;

namespace {

const char* kImages = "images.txt";
const char* kPositions = "positions.npy";
const char* kTimestamps = "timestamps.npy";
const char* kSeqBounds = "seq_bounds.npy";
const char* kYaml = "traversal.yaml";
const char* kFrames = "frames";  // a folder: the images of a log that holds them inside it (a ROS bag, a video)

// "out/" for messages: a folder reads as one.
std::string folder_text(const std::string& dir) { return !dir.empty() && dir.back() == '/' ? dir : dir + "/"; }

std::string in_folder(const std::string& dir, const char* file) { return (fs::path(dir) / file).string(); }

// Whether `frames_dir` is an earlier bag's or video's frames: traversal.yaml says frames/ was
// written by the route builder (frames_folder: written), and it holds only numbered .png / .jpg
// files.
bool holds_only_bag_frames(const std::string& dir, const std::string& frames_dir) {
  try {
    const YAML::Node old = YAML::LoadFile(in_folder(dir, kYaml));
    if (!old.IsMap() || !old["frames_folder"] || old["frames_folder"].as<std::string>() != "written") return false;
  } catch (const YAML::Exception&) {
    return false;  // no traversal.yaml (or not one): nothing says frames/ is ours
  }
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(frames_dir, ec)) {
    const std::string file = entry.path().filename().string();
    const std::string ext = entry.path().extension().string();
    const bool numbered = file.size() == 10 && std::all_of(file.begin(), file.begin() + 6, ::isdigit);
    if (!entry.is_regular_file() || !numbered || (ext != ".png" && ext != ".jpg")) return false;
  }
  return !ec;
}

// Refuses a folder that holds anything a traversal folder does not; creates a missing one. With
// `replaces_frames` (a log's frames are to be written), an existing frames/ must be an earlier
// bag's or video's, which is replaced: a folder of the user's own images there is refused, never
// removed.
void prepare_folder(const std::string& dir, bool replaces_frames) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw UserError(dir + ": is a file, expected a folder for the traversal");
  }
  if (!fs::exists(dir, ec)) {
    fs::create_directories(dir, ec);
    if (ec) throw UserError(folder_text(dir) + ": cannot create the folder: " + ec.message());
    return;
  }
  const std::set<std::string> known = {kImages, kPositions, kTimestamps, kSeqBounds, kYaml};
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
    const std::string file = entry.path().filename().string();
    if (file == kFrames && entry.is_directory()) continue;
    if (known.count(file) == 0) {
      throw UserError(folder_text(dir) + ": holds '" + file +
                      "', which is not part of a traversal folder (expected a new folder or one that holds only "
                      "images.txt, positions.npy, timestamps.npy, seq_bounds.npy, traversal.yaml, frames/)");
    }
  }
  if (ec) throw UserError(folder_text(dir) + ": cannot list the folder: " + ec.message());
  const std::string frames = in_folder(dir, kFrames);
  if (replaces_frames && fs::exists(frames, ec) && !holds_only_bag_frames(dir, frames)) {
    throw UserError(folder_text(frames) +
                    ": is not an earlier bag's or video's frames (expected only 000000.png-style files, "
                    "and traversal.yaml's frames_folder: written); give another --out, or remove it if a write was "
                    "cut short");
  }
}

// An image's line in images.txt: relative to `dir` when under dir's parent, else absolute.
std::string listed_path(const RouteFrame& f, const fs::path& dir_absolute) {
  if (f.file.empty()) return f.name;
  const fs::path image = fs::absolute(f.file).lexically_normal();
  const fs::path parent = dir_absolute.parent_path();
  const fs::path from_parent = image.lexically_relative(parent);
  const bool under_parent = !from_parent.empty() && *from_parent.begin() != "..";
  return under_parent ? image.lexically_relative(dir_absolute).string() : image.string();
}

void remove_file(const std::string& path) {
  std::error_code ec;
  fs::remove(path, ec);
  if (ec) throw UserError(path + ": cannot remove: " + ec.message());
}

std::string yaml_text(const std::string& name, const BuiltRoute& route, const GpsTrack& track,
                      const std::vector<std::string>& source_files, const RouteOptions& o, bool frames_written) {
  YAML::Emitter y;
  y << YAML::BeginMap;
  y << YAML::Key << "name" << YAML::Value << name;
  y << YAML::Key << "frames" << YAML::Value << route.frames.size();
  y << YAML::Key << "sequences" << YAML::Value << sequence_count(route.seq_bounds);
  y << YAML::Key << "projection" << YAML::Value << (track.projected ? "UTM" : "none");
  y << YAML::Key << "zone" << YAML::Value << (track.projected ? track.zone : 0);
  y << YAML::Key << "hemisphere" << YAML::Value << (track.projected ? (track.north ? "north" : "south") : "none");
  y << YAML::Key << "timestamps" << YAML::Value << route.has_times;
  y << YAML::Key << "matched_by" << YAML::Value << (route.matched_by_name ? "image name" : "time");
  if (frames_written) y << YAML::Key << "frames_folder" << YAML::Value << "written";  // frames/ is ours to replace
  y << YAML::Key << "track" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "source" << YAML::Value << track.source;
  y << YAML::Key << "fixes" << YAML::Value << track.fixes.size();
  y << YAML::EndMap;
  y << YAML::Key << "sources" << YAML::Value << YAML::BeginSeq;
  for (const std::string& file : source_files) {
    std::error_code ec;
    const uintmax_t bytes = fs::file_size(file, ec);
    const std::string digest = sha256_file(file);  // names the file when it is missing
    y << YAML::BeginMap << YAML::Key << "path" << YAML::Value << fs::absolute(file).lexically_normal().string();
    y << YAML::Key << "bytes" << YAML::Value << static_cast<uint64_t>(bytes);
    y << YAML::Key << "sha256" << YAML::Value << digest << YAML::EndMap;
  }
  y << YAML::EndSeq;
  y << YAML::Key << "route" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "every_metres" << YAML::Value << o.every_metres;
  y << YAML::Key << "gap_seconds" << YAML::Value << o.gap_seconds;
  y << YAML::Key << "jump_metres" << YAML::Value << o.jump_metres;
  y << YAML::EndMap;
  y << YAML::Key << "dropped" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "unmatched" << YAML::Value << route.dropped_unmatched;
  y << YAML::Key << "outside_track" << YAML::Value << route.dropped_outside_track;
  y << YAML::Key << "spacing" << YAML::Value << route.dropped_spacing;
  y << YAML::EndMap;
  y << YAML::EndMap;
  return std::string("# A traversal folder written by seqmatchnet's route builder (seqmatchnet/data/route/).\n") +
         y.c_str() + "\n";
}

// traversal.yaml's scalar `key`, wording a missing or mistyped one with the file.
template <typename T>
T yaml_value(const YAML::Node& root, const std::string& file, const char* key, const char* expected) {
  const YAML::Node node = root[key];
  if (!node) throw UserError(file + ": no key '" + key + "' (expected " + expected + ")");
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw UserError(file + ": " + key + " is '" + (node.IsScalar() ? node.Scalar() : "not a scalar") + "', expected " +
                    expected);
  }
}

}  // namespace

std::string traversal_frames_folder(const std::string& dir) { return in_folder(dir, kFrames); }

void write_traversal_folder(const std::string& dir, const std::string& name, const BuiltRoute& route,
                            const GpsTrack& track, const std::vector<std::string>& source_files, const RouteOptions& o,
                            const std::function<void()>& write_frames) {
  if (route.frames.empty()) throw UserError(folder_text(dir) + ": the route has no frames");
  if (route.seq_bounds.size() != route.frames.size()) {
    throw std::logic_error("route has " + std::to_string(route.seq_bounds.size()) + " sequence bounds for " +
                           std::to_string(route.frames.size()) + " frames");
  }
  prepare_folder(dir, static_cast<bool>(write_frames));
  // Hashing the sources first: a missing source fails before anything is replaced.
  const std::string yaml = yaml_text(name, route, track, source_files, o, static_cast<bool>(write_frames));
  // The old traversal.yaml goes first, so that a write cut short leaves a folder that reads as incomplete.
  remove_file(in_folder(dir, kYaml));
  if (write_frames) {
    // An earlier log's frames go: the new images.txt names only the ones written now.
    std::error_code ec;
    fs::remove_all(traversal_frames_folder(dir), ec);
    if (ec) throw UserError(traversal_frames_folder(dir) + ": cannot remove: " + ec.message());
    write_frames();
  }

  fs::path dir_absolute = fs::absolute(dir).lexically_normal();
  if (!dir_absolute.has_filename()) dir_absolute = dir_absolute.parent_path();  // "out/" -> "/.../out"
  const auto n = static_cast<int64_t>(route.frames.size());
  std::string images;
  Matrix<double> positions(n, 2), timestamps(n, 1);
  Matrix<int64_t> bounds(n, 2);
  for (int64_t i = 0; i < n; ++i) {
    const RouteFrame& f = route.frames[static_cast<size_t>(i)];
    images += listed_path(f, dir_absolute) + "\n";
    positions(i, 0) = f.easting;
    positions(i, 1) = f.northing;
    timestamps(i, 0) = f.t;
    bounds(i, 0) = route.seq_bounds[static_cast<size_t>(i)].first;
    bounds(i, 1) = route.seq_bounds[static_cast<size_t>(i)].second;
  }
  write_text_file(in_folder(dir, kImages), images);
  write_npy(in_folder(dir, kPositions), positions);
  if (route.has_times) {
    write_npy(in_folder(dir, kTimestamps), timestamps);
  } else {
    remove_file(in_folder(dir, kTimestamps));
  }
  write_npy(in_folder(dir, kSeqBounds), bounds);
  write_text_file(in_folder(dir, kYaml), yaml);
}

TraversalFolder read_traversal_folder(const std::string& dir) {
  std::error_code ec;
  const std::string shown = folder_text(dir);
  if (!fs::exists(dir, ec)) throw UserError(shown + ": folder not found");
  if (!fs::is_directory(dir, ec)) throw UserError(dir + ": is a file, expected a traversal folder");
  TraversalFolder t;
  t.dir = dir;
  const std::string yaml_file = in_folder(dir, kYaml);
  if (!fs::exists(yaml_file, ec)) {
    throw UserError(shown + ": no traversal.yaml (expected a traversal folder written by the route builder)");
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_file);
  } catch (const YAML::Exception& e) {
    throw UserError(yaml_file + ": not YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ")");
  }
  if (!root.IsMap()) throw UserError(yaml_file + ": expected a mapping of keys (name, frames, projection, ...)");
  t.name = yaml_value<std::string>(root, yaml_file, "name", "the traversal's name");
  t.frames = yaml_value<int64_t>(root, yaml_file, "frames", "a count of frames >= 1");
  if (t.frames < 1) throw UserError(yaml_file + ": frames is " + std::to_string(t.frames) + ", expected a count of frames >= 1");
  const std::string projection = yaml_value<std::string>(root, yaml_file, "projection", "UTM or none");
  const std::string hemisphere = yaml_value<std::string>(root, yaml_file, "hemisphere", "north, south or none");
  t.zone = yaml_value<int>(root, yaml_file, "zone", "a UTM zone 1-60, or 0 without projection");
  if (projection == "UTM") {
    if (t.zone < 1 || t.zone > 60 || (hemisphere != "north" && hemisphere != "south")) {
      throw UserError(yaml_file + ": projection UTM needs a zone 1-60 and hemisphere north or south, found zone " +
                      std::to_string(t.zone) + ", hemisphere " + hemisphere);
    }
    t.projected = true;
    t.north = hemisphere == "north";
  } else if (projection == "none") {
    if (t.zone != 0 || hemisphere != "none") {
      throw UserError(yaml_file + ": projection none needs zone 0 and hemisphere none, found zone " +
                      std::to_string(t.zone) + ", hemisphere " + hemisphere);
    }
  } else {
    throw UserError(yaml_file + ": projection is '" + projection + "', expected UTM or none");
  }

  t.images = in_folder(dir, kImages);
  t.positions = in_folder(dir, kPositions);
  t.seq_bounds = in_folder(dir, kSeqBounds);
  const std::string timestamps = in_folder(dir, kTimestamps);
  t.timestamps = fs::exists(timestamps, ec) ? timestamps : "";
  read_traversal_images(t);
  read_traversal_positions(t);
  read_traversal_seq_bounds(t);
  if (!t.timestamps.empty()) {
    const Matrix<double> times = read_npy_float64(t.timestamps);
    if (times.rows != t.frames || times.cols != 1) {
      throw UserError(t.timestamps + " is [" + std::to_string(times.rows) + ", " + std::to_string(times.cols) +
                      "], expected [frames, 1] = [" + std::to_string(t.frames) + ", 1]");
    }
  }
  return t;
}

std::vector<std::string> read_traversal_images(const TraversalFolder& t) {
  std::error_code ec;
  if (!fs::exists(t.images, ec)) throw UserError(t.images + ": file not found (expected one image path per frame)");
  std::ifstream in(t.images, std::ios::binary);
  if (!in) throw UserError(t.images + ": cannot read");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  if (in.bad()) throw UserError(t.images + ": cannot read");
  if (static_cast<int64_t>(lines.size()) != t.frames) {
    throw UserError(t.images + " has " + std::to_string(lines.size()) + " lines, expected frames = " +
                    std::to_string(t.frames) + " (traversal.yaml)");
  }
  return lines;
}

Matrix<double> read_traversal_positions(const TraversalFolder& t) {
  Matrix<double> p = read_npy_float64(t.positions);
  if (p.rows != t.frames || p.cols != 2) {
    throw UserError(t.positions + " is [" + std::to_string(p.rows) + ", " + std::to_string(p.cols) +
                    "], expected [frames, 2] = [" + std::to_string(t.frames) + ", 2]");
  }
  return p;
}

std::vector<std::pair<int64_t, int64_t>> read_traversal_seq_bounds(const TraversalFolder& t) {
  const Matrix<int64_t> b = read_npy_int64(t.seq_bounds);
  if (b.rows != t.frames || b.cols != 2) {
    throw UserError(t.seq_bounds + " is [" + std::to_string(b.rows) + ", " + std::to_string(b.cols) +
                    "], expected [frames, 2] = [" + std::to_string(t.frames) + ", 2]");
  }
  std::vector<std::pair<int64_t, int64_t>> bounds(static_cast<size_t>(t.frames));
  for (int64_t i = 0; i < t.frames; ++i) {
    const int64_t start = b(i, 0), end = b(i, 1);
    if (!(start >= 0 && start <= i && i < end && end <= t.frames)) {
      throw UserError(t.seq_bounds + ": frame " + std::to_string(i) + " has bounds [" + std::to_string(start) + ", " +
                      std::to_string(end) + "), expected a [start, end) around it within [0, " +
                      std::to_string(t.frames) + "]");
    }
    bounds[static_cast<size_t>(i)] = {start, end};
  }
  return bounds;
}

}  // namespace seqmatchnet
