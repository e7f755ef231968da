#include "seqmatchnet/localize/map_build.h"

#include <filesystem>
#include <optional>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/sha256.h"
#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/data/io/tensor_io.h"
#include "seqmatchnet/data/route/traversal_folder.h"
#include "seqmatchnet/data/route/utm.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/localize/calibration.h"
#include "seqmatchnet/localize/frame_names.h"
#include "seqmatchnet/localize/map_bundle.h"
#include "seqmatchnet/localize/map_model.h"
#include "seqmatchnet/match/velocity.h"
#include "seqmatchnet/model/checkpoint.h"
#include "seqmatchnet/model/export_model.h"
#include "seqmatchnet/model/image_descriptors.h"
#include "seqmatchnet/provenance/build_info.h"
#include "seqmatchnet/provenance/host_info.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {

namespace fs = std::filesystem;

void MapSource::check(const std::string& what) const {
  if (!traversal.empty() && !descriptors.empty()) {
    throw UserError(what + ": give a traversal folder or descriptors with their positions, not both");
  }
  if (!descriptors.empty() && positions.empty()) {
    throw UserError(what + ": descriptors " + descriptors + " need their positions ([N, 1] or [N, 2]) as well");
  }
  if (descriptors.empty() && (!positions.empty() || !names.empty() || !seq_bounds.empty() || !timestamps.empty())) {
    throw UserError(what + ": positions, names, bounds and timestamps go with descriptors (a traversal folder has its own)");
  }
}

void MapBuildOptions::check() const {
  if (out.empty()) throw UserError("--out: expected the map's folder");
  if (seq_len < 0) throw UserError("--seq-len: expected L >= 1");
  check_velocities(velocities, "", "--velocities");
  if (!(radius > 0)) throw UserError("--radius: expected a localisation radius > 0, got " + fmt::format("{:g}", radius));
  if (!image_size.empty() && (image_size.size() != 2 || image_size[0] < 1 || image_size[1] < 1)) {
    throw UserError("--image-size: expected WIDTHxHEIGHT");
  }
  if (patch < 1) throw UserError("--patch: expected a patch side >= 1");
  if (utm_zone < 0 || utm_zone > 60) throw UserError("--utm-zone: expected a UTM zone 1-60");
  if (!(target_precision > 0 && target_precision <= 1)) {
    throw UserError("--target-precision: expected a precision in (0, 1], got " + fmt::format("{:g}", target_precision));
  }
  calibrate.check("--calibrate");
  localizer.check("localize");
}

namespace {

// A drive's frames before the model, with what the map keeps of them.
struct DriveFrames {
  torch::Tensor inputs;      // [N, dim] float32 or [N, H, W, C] uint8
  torch::Tensor positions;   // [N, P] float64
  torch::Tensor seq_bounds;  // [N, 2] int64
  torch::Tensor timestamps;  // [N] float64 or undefined
  std::vector<std::string> names;
  int zone = 0;
  bool north = true;
  std::string source;
  nlohmann::json sha256 = nlohmann::json::object();  // file -> digest
};

torch::Tensor tensor_of(const Matrix<double>& m) {
  return torch::from_blob(const_cast<double*>(m.values.data()), {m.rows, m.cols}, torch::kFloat64).clone();
}
torch::Tensor tensor_of(const Matrix<int64_t>& m) {
  return torch::from_blob(const_cast<int64_t*>(m.values.data()), {m.rows, m.cols}, torch::kLong).clone();
}

void require_rows(const std::string& file, int64_t rows, int64_t frames, const std::string& of) {
  if (rows != frames) {
    throw UserError(fmt::format("{}: {} rows, expected one per frame of {} ({})", file, rows, of, frames));
  }
}

// The images of a traversal folder as `input` wants them.
torch::Tensor describe_traversal(const TraversalFolder& t, const MapInput& input) {
  DescribeOptions o;
  o.size = {input.width, input.height};
  o.patch = input.patch;
  if (input.kind == MapInputKind::kPatchnorm) {
    const ImageDescriptors d = describe_images(t.images, o, torch::kCPU, 0);
    require_rows(t.images, d.descriptors.size(0), t.frames, t.dir);
    return d.descriptors;
  }
  const ImageStack stack = decode_image_pixels(t.images, o, input.channels);
  require_rows(t.images, stack.frames, t.frames, t.dir);
  return torch::from_blob(const_cast<uint8_t*>(stack.pixels.data()), {stack.frames, stack.height, stack.width, stack.channels},
                          torch::kUInt8)
      .clone();
}

DriveFrames read_drive(const MapSource& s, const MapInput& input, int utm_zone, bool north) {
  DriveFrames f;
  if (!s.traversal.empty()) {
    if (input.kind == MapInputKind::kDescriptors) {
      throw UserError(s.traversal + ": the map was built from descriptors made elsewhere: give descriptors with positions, "
                                    "not a traversal folder");
    }
    const TraversalFolder t = read_traversal_folder(s.traversal);
    f.source = s.traversal;
    f.names = read_traversal_images(t);
    f.positions = tensor_of(read_traversal_positions(t));
    f.seq_bounds = torch::empty({t.frames, 2}, torch::kLong);
    const auto bounds = read_traversal_seq_bounds(t);
    auto b = f.seq_bounds.accessor<int64_t, 2>();
    for (int64_t i = 0; i < t.frames; ++i) {
      b[i][0] = bounds[static_cast<size_t>(i)].first;
      b[i][1] = bounds[static_cast<size_t>(i)].second;
    }
    if (!t.timestamps.empty()) f.timestamps = tensor_of(read_position_matrix(t.timestamps)).select(1, 0).contiguous();
    f.zone = t.projected ? t.zone : 0;
    f.north = t.north;
    for (const std::string& file : {t.images, t.positions, t.seq_bounds}) f.sha256[file] = sha256_file(file);
    f.inputs = describe_traversal(t, input);
    return f;
  }
  if (input.kind != MapInputKind::kDescriptors) {
    throw UserError(s.descriptors + ": the map is of images (" + choice_name(input.kind) +
                    "): give a traversal folder, not descriptors");
  }
  f.source = s.descriptors;
  f.inputs = read_descriptor_tensor(s.descriptors);
  const int64_t n = f.inputs.size(0);
  if (f.inputs.size(1) != input.dim) {
    throw UserError(fmt::format("{}: {}-D descriptors, the map takes {}-D", s.descriptors, f.inputs.size(1), input.dim));
  }
  f.positions = tensor_of(read_position_matrix(s.positions));
  require_rows(s.positions, f.positions.size(0), n, s.descriptors);
  if (f.positions.size(1) != 1 && f.positions.size(1) != 2) {
    throw UserError(fmt::format("{}: {} columns, expected positions [N, 1] or [N, 2]", s.positions, f.positions.size(1)));
  }
  f.names = read_frame_names(s.names, n, s.descriptors);
  f.seq_bounds = s.seq_bounds.empty() ? single_sequence_bounds(n) : tensor_of(read_seq_bounds_matrix(s.seq_bounds));
  require_rows(s.seq_bounds, f.seq_bounds.size(0), n, s.descriptors);
  if (!s.timestamps.empty()) {
    const torch::Tensor t = tensor_of(read_position_matrix(s.timestamps));
    require_rows(s.timestamps, t.size(0), n, s.descriptors);
    f.timestamps = t.select(1, 0).contiguous();
  }
  f.zone = utm_zone;
  f.north = north;
  for (const std::string& file : {s.descriptors, s.positions, s.names, s.seq_bounds, s.timestamps}) {
    if (!file.empty()) f.sha256[file] = sha256_file(file);
  }
  return f;
}

// Puts the model into the staging folder as model.pt; returns what it is (nullopt: no model).
std::optional<ExportFacts> stage_model(const MapModelSource& model, const MapStaging& staging, int64_t seq_len) {
  const std::string target = staging.path("model.pt");
  if (model.checkpoint) {
    const LoadedCheckpoint& loaded = *model.checkpoint;
    if (loaded.model->input() == ModelInput::kWindows) {
      throw UserError(model.checkpoint_path + ": a " + choice_name(loaded.record.kind) +
                      " checkpoint (one descriptor per window): a map takes a transform, cnn or image_model one");
    }
    export_model(loaded.model, seq_len > 0 ? seq_len : loaded.state.seq_len, target, model.provenance);
  } else if (!model.export_file.empty()) {
    // Verified before it is copied (a damaged or foreign file is refused); the copy is the same bytes.
    const ExportFacts facts = read_export_facts(model.export_file);
    std::error_code error;
    fs::copy_file(model.export_file, target, fs::copy_options::overwrite_existing, error);
    if (error) throw UserError(model.export_file + ": cannot copy into the map: " + error.message());
    return facts;
  } else {
    return std::nullopt;
  }
  return read_export_facts(target);
}

// What one frame is before the model, for a map of `reference` through a model of `facts`.
MapInput input_for(const MapSource& reference, const std::optional<ExportFacts>& facts, const MapBuildOptions& o,
                   const std::string& model_name) {
  MapInput in;
  const bool images_model = facts && facts->kind != MapModelKind::kTransform;
  if (!reference.descriptors.empty()) {
    if (images_model) {
      throw UserError(model_name + ": a " + choice_name(facts->kind) +
                      " reads images: give --reference TRAVERSAL_DIR, not descriptors");
    }
    in.kind = MapInputKind::kDescriptors;
    in.dim = read_descriptor_tensor(reference.descriptors).size(1);
  } else if (images_model) {
    in.kind = MapInputKind::kPixels;
    in.width = facts->width;
    in.height = facts->height;
    in.channels = facts->channels;
    in.dim = in.width * in.height * in.channels;
    if (!o.image_size.empty()) spdlog::warn("--image-size: the {} takes {}x{} frames; ignored", choice_name(facts->kind), in.width, in.height);
  } else {
    in.kind = MapInputKind::kPatchnorm;
    if (!o.image_size.empty()) {
      in.width = o.image_size[0];
      in.height = o.image_size[1];
    }
    in.patch = o.patch;
    in.dim = in.width * in.height;
  }
  if (facts && facts->kind == MapModelKind::kTransform && facts->in_dim != in.dim) {
    throw UserError(fmt::format("{}: model is for {}-D descriptors, the map's frames are {}-D ({})", model_name,
                                facts->in_dim, in.dim,
                                in.kind == MapInputKind::kPatchnorm
                                    ? fmt::format("patchnorm at {}x{}: give --image-size", in.width, in.height)
                                    : reference.descriptors));
  }
  return in;
}

torch::Tensor latlon_of(const torch::Tensor& positions, int zone, bool north, const std::string& source) {
  if (positions.size(1) != 2) throw UserError(source + ": UTM positions need two columns (easting, northing)");
  const int64_t n = positions.size(0);
  torch::Tensor out = torch::empty({n, 2}, torch::kFloat64);
  const auto p = positions.accessor<double, 2>();
  auto o = out.accessor<double, 2>();
  for (int64_t i = 0; i < n; ++i) {
    try {
      const LatLon ll = from_utm({p[i][0], p[i][1], zone, north});
      o[i][0] = ll.lat;
      o[i][1] = ll.lon;
    } catch (const UserError& e) {
      throw UserError(fmt::format("{}: frame {}: {}", source, i, e.what()));
    }
  }
  return out;
}

nlohmann::json build_provenance(const DriveFrames& drive, const MapModelSource& model) {
  nlohmann::json p;
  const BuildInfo& b = build_info();
  p["seqmatchnet_version"] = b.version;
  p["git_commit"] = b.git_commit;
  p["git_tree"] = b.git_tree;
  p["command_line"] = command_line();
  p["created"] = now_utc();
  p["reference"] = {{"source", drive.source}, {"sha256", drive.sha256}};
  if (model.checkpoint) {
    p["model"] = {{"checkpoint", model.checkpoint_path}, {"sha256", sha256_file(model.checkpoint_path)}};
  } else if (!model.export_file.empty()) {
    p["model"] = {{"export", model.export_file}, {"sha256", sha256_file(model.export_file)}};
  } else {
    p["model"] = nullptr;
  }
  return p;
}

}  // namespace

MapManifest build_map(const MapSource& reference, const MapModelSource& model, const MapBuildOptions& o) {
  o.check();
  reference.check("--reference");
  if (!reference.given()) throw UserError("--reference: expected a traversal folder (or --descriptors with --positions)");
  MapStaging staging(o.out, o.overwrite);
  const std::optional<ExportFacts> facts = stage_model(model, staging, o.seq_len);
  const std::string model_name = model.checkpoint ? model.checkpoint_path : model.export_file;

  MapContents c;
  MapManifest& m = c.manifest;
  m.model = facts ? facts->kind : MapModelKind::kNone;
  m.input = input_for(reference, facts, o, model_name);
  m.seq_len = o.seq_len > 0 ? o.seq_len : facts && facts->seq_len > 0 ? facts->seq_len : 5;
  m.velocities = o.velocities;
  m.radius = o.radius;
  const Precision precision = facts ? resolve_precision(o.precision, torch::kCPU) : Precision::kFp32;
  m.embedding_precision = precision;

  DriveFrames drive = read_drive(reference, m.input, o.utm_zone, o.north);
  const int64_t n = drive.inputs.size(0);
  if (n < m.seq_len) throw UserError(fmt::format("{}: {} frames, fewer than L = {}", drive.source, n, m.seq_len));
  m.utm_zone = drive.zone;
  m.north = drive.north;
  m.dim = facts ? facts->out_dim : m.input.dim;
  m.frames = n;
  m.position_dims = drive.positions.size(1);
  m.provenance = build_provenance(drive, model);

  const MapModel embedder(m, facts ? staging.path("model.pt") : "", precision);
  spdlog::info("embedding {} map frames ({}, {} -> {}-D)", n, choice_name(m.model), choice_name(m.input.kind), m.dim);
  c.descriptors = embedder.embed(drive.inputs).contiguous();
  drive.inputs = torch::Tensor();
  c.positions = drive.positions;
  if (m.utm_zone != 0) c.latlon = latlon_of(c.positions, m.utm_zone, m.north, drive.source);
  c.seq_bounds = drive.seq_bounds;
  c.timestamps = drive.timestamps;
  c.names = std::move(drive.names);

  if (o.calibrate.given()) {
    DriveFrames q = read_drive(o.calibrate, m.input, o.utm_zone, o.north);
    if (q.zone != m.utm_zone && q.zone != 0 && m.utm_zone != 0) {
      throw UserError(fmt::format("{}: positions in UTM zone {}, the map's are in zone {}", q.source, q.zone, m.utm_zone));
    }
    CalibrationDrive d;
    d.embedded = embedder.embed(q.inputs).contiguous();
    d.positions = q.positions;
    d.seq_bounds = q.seq_bounds;
    d.names = q.names;
    d.source = q.source;
    std::string digests;
    for (const auto& [file, digest] : q.sha256.items()) digests += file + " " + digest.get<std::string>() + "\n";
    d.sha256 = sha256_hex(digests);
    const auto staged = std::make_shared<const LoadedMap>(staging.staged(c));
    std::tie(m.global, m.track) = calibrate_global_and_track(staged, d, o.target_precision, o.localizer);
  }
  return staging.commit(std::move(c));
}

}  // namespace seqmatchnet
