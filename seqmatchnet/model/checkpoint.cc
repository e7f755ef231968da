#include "seqmatchnet/model/checkpoint.h"

#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/sha256.h"
#include "seqmatchnet/common/zip_check.h"
#include "seqmatchnet/model/archive_digest.h"
#include "seqmatchnet/model/model_factory.h"
#include "seqmatchnet/runtime/error_line.h"

namespace seqmatchnet {

namespace {

constexpr int64_t kFormatVersion = 2;     // 2: checksums, provenance and results entries
constexpr const char* kMagic = "seqmatchnet_checkpoint";
constexpr const char* kChecksums = "checksums";
constexpr const char* kChecksumsDigest = "checksums_sha256";

using torch::serialize::InputArchive;
using torch::serialize::OutputArchive;

torch::Tensor string_tensor(const std::string& s) {
  torch::Tensor t = torch::empty({static_cast<int64_t>(s.size())}, torch::kUInt8);
  std::memcpy(t.data_ptr<uint8_t>(), s.data(), s.size());
  return t;
}

std::string tensor_string(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kUInt8).contiguous();
  return std::string(reinterpret_cast<const char*>(c.data_ptr<uint8_t>()), static_cast<size_t>(c.numel()));
}

torch::Tensor read(InputArchive& archive, const char* key) {
  torch::Tensor t;
  archive.read(key, t);
  return t;
}

// An entry that format 1 lacks reads as "".
std::string read_optional_string(InputArchive& archive, const char* key) {
  torch::Tensor t;
  return archive.try_read(key, t) ? tensor_string(t) : std::string();
}

bool archive_has_key(InputArchive& archive, const std::string& key) {
  for (const std::string& k : archive.keys()) {
    if (k == key) return true;
  }
  return false;
}

// "a, b, c" of at most three names, "a, b, c and 4 more" beyond.
std::string list_entry_names(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size() && i < 3; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > 3) out += " and " + std::to_string(names.size() - 3) + " more";
  return out;
}

// Compares the archive with its checksum table; UserError naming what differs.
int64_t verify_checksums(const std::string& path, InputArchive& archive) {
  const std::string table = read_optional_string(archive, kChecksums);
  if (read_optional_string(archive, kChecksumsDigest) != sha256_hex(table)) {
    throw UserError(path + ": damaged: checksum mismatch in the checksum table");
  }
  const nlohmann::json expected = nlohmann::json::parse(table).at("entries");
  const std::map<std::string, std::string> actual = archive_digests(archive, {kChecksums, kChecksumsDigest});
  std::vector<std::string> mismatched, missing, unexpected;
  for (const auto& [name, digest] : expected.items()) {
    const auto it = actual.find(name);
    if (it == actual.end()) {
      missing.push_back(name);
    } else if (it->second != digest.get<std::string>()) {
      mismatched.push_back(name);
    }
  }
  for (const auto& [name, digest] : actual) {
    if (!expected.contains(name)) unexpected.push_back(name);
  }
  if (!mismatched.empty()) throw UserError(path + ": damaged: checksum mismatch in " + list_entry_names(mismatched));
  if (!missing.empty()) throw UserError(path + ": damaged: missing " + list_entry_names(missing));
  if (!unexpected.empty()) throw UserError(path + ": damaged: entries without a checksum: " + list_entry_names(unexpected));
  return static_cast<int64_t>(expected.size());
}

// Opens `path` as a checkpoint archive, identifies it and verifies its checksums.
CheckpointIntegrity open_checkpoint(const std::string& path, InputArchive& archive) {
  if (!std::filesystem::is_regular_file(path)) throw UserError(path + ": checkpoint not found");
  // Before LibTorch parses anything: a damaged object graph can crash its parser.
  const std::vector<std::string> damaged_tensors = require_sound_zip(path, "a seqmatchnet checkpoint");
  try {
    archive.load_from(path);
  } catch (const std::exception& e) {  // c10::Error, and torch::jit::ErrorReport for damaged code/
    throw UserError(path + ": not a seqmatchnet checkpoint, or damaged (LibTorch cannot read it: " + first_error_line(e) + ")");
  }
  CheckpointIntegrity integrity;
  try {
    if (!archive_has_key(archive, kMagic)) {
      if (archive_has_key(archive, "seq_len") && archive_has_key(archive, "weight")) {
        throw UserError(path + ": a TorchScript export (seqmatchnet export), not a training checkpoint "
                               "(use checkpoints/best.pt of the train run)");
      }
      throw UserError(path + ": not a seqmatchnet checkpoint (a LibTorch archive without seqmatchnet's entries; "
                             "expected a file written by `seqmatchnet train`)");
    }
    if (archive_has_key(archive, kChecksums)) integrity.entries = verify_checksums(path, archive);
    integrity.verified = integrity.entries > 0;
    integrity.format_version = read(archive, kMagic).item<int64_t>();
  } catch (const UserError&) {
    throw;
  } catch (const std::exception& e) {
    throw UserError(path + ": damaged: " + first_error_line(e));
  }
  if (integrity.format_version < 1 || integrity.format_version > kFormatVersion) {
    throw UserError(path + ": checkpoint format " + std::to_string(integrity.format_version) +
                    " is not one this seqmatchnet reads (1.." + std::to_string(kFormatVersion) +
                    "): damaged, or written by a newer seqmatchnet");
  }
  if (integrity.format_version >= 2 && !integrity.verified) {
    throw UserError(path + ": damaged: the checksum table is missing");
  }
  // Without checksums (format 1) the zip's CRC-32 is all there is; with them, a tensor whose
  // bytes match its SHA-256 under a damaged CRC field is intact.
  if (!integrity.verified && !damaged_tensors.empty()) {
    throw UserError(path + ": damaged: " + damaged_tensors.front() + " fails its CRC-32 check");
  }
  if (!integrity.verified) {
    spdlog::warn("{}: checkpoint format 1 has no checksums: its weights cannot be verified (re-train or re-save "
                 "with this version to get them)",
                 path);
  }
  return integrity;
}

// The miner's flat cache [q, count, negatives..., q, count, ...] is walked by count: an
// inconsistent one (format 1 files have no checksum) would read past its end.
void check_negative_cache(const std::string& path, const torch::Tensor& cache) {
  const torch::Tensor c = cache.to(torch::kInt64).contiguous();
  const int64_t* v = c.data_ptr<int64_t>();
  for (int64_t i = 0; i + 1 < c.numel();) {
    if (v[i + 1] < 0 || v[i + 1] > c.numel() - i - 2) throw UserError(path + ": damaged: negative_cache is inconsistent");
    i += 2 + v[i + 1];
  }
}

void write_state(OutputArchive& archive, const ModelRecord& model, const CheckpointState& state) {
  archive.write(kMagic, torch::tensor(kFormatVersion));
  // Only other kinds than the transform write these: a transform's checkpoint stays as it always was.
  if (model.kind != ModelKind::kTransform) {
    archive.write("model_kind", string_tensor(choice_name(model.kind)));
    archive.write("kernel_size", torch::tensor(model.kernel_size));
  }
  const torch::Tensor dims = torch::tensor({model.in_dim, model.out_dim, state.seq_len, state.epoch, state.best_epoch,
                                            state.stale_epochs});
  archive.write("dims", dims);
  archive.write("best_score", torch::tensor(state.best_score, torch::kFloat64));
  archive.write("history_json", string_tensor(state.history_json));
  archive.write("optimizer_name", string_tensor(state.optimizer));
  archive.write("negative_cache", state.negative_cache.defined() ? state.negative_cache : torch::empty({0}, torch::kInt64));
  if (state.mid_epoch()) {
    archive.write("epoch_order", state.epoch_order);
    archive.write("chunk_triplets", state.chunk_triplets.defined() ? state.chunk_triplets : torch::empty({0}, torch::kInt64));
    archive.write("epoch_position_json", string_tensor(state.epoch_position_json));
  }
  archive.write("provenance_json", string_tensor(state.provenance_json));
  archive.write("results_json", string_tensor(state.results_json));
  if (!model.config_json.empty()) archive.write("image_config_json", string_tensor(model.config_json));
  if (!model.backbone.empty()) archive.write("backbone_torchscript", string_tensor(model.backbone));
}

// Adds the checksum table of everything `archive` holds, then writes it to `path` atomically.
// The digests are taken from the archive read back from memory, exactly as a later load walks
// the file.
void save_with_checksums(const std::string& path, OutputArchive& archive) {
  std::stringstream image;
  archive.save_to(image);
  InputArchive reread;
  reread.load_from(image);
  nlohmann::json table = {{"algorithm", "sha256"}, {"entries", archive_digests(reread)}};
  const std::string text = table.dump();
  archive.write(kChecksums, string_tensor(text));
  archive.write(kChecksumsDigest, string_tensor(sha256_hex(text)));
  // Through a stream that never fails towards LibTorch: on a failed write its serialiser throws
  // again from a destructor while unwinding, which ends the process (atomic_file.h).
  write_stream_atomically(path, [&](std::ostream& out) { archive.save_to(out); });
}

// The model's record and the training state; a file's "rng_state" (written until the trainer's
// randomness became keyed by seed and epoch) is not read.
std::pair<ModelRecord, CheckpointState> read_state(const std::string& path, InputArchive& archive) {
  ModelRecord m;
  CheckpointState s;
  const std::string kind = read_optional_string(archive, "model_kind");
  if (!kind.empty()) {
    const std::optional<ModelKind> parsed = parse_choice<ModelKind>(kind);
    if (!parsed || *parsed == ModelKind::kTransform || is_fixed_kind(*parsed)) {
      throw UserError(path + ": model_kind '" + kind + "' is not one this seqmatchnet reads (transform, seqnet, cnn, image_model)");
    }
    m.kind = *parsed;
    m.kernel_size = read(archive, "kernel_size").item<int64_t>();
    if (m.kernel_size <= 0) throw UserError(path + ": damaged: impossible kernel_size");
  }
  const torch::Tensor dims = read(archive, "dims").to(torch::kInt64);
  if (dims.numel() != 6) throw UserError(path + ": damaged: dims holds " + std::to_string(dims.numel()) + " values, expected 6");
  m.in_dim = dims[0].item<int64_t>();
  m.out_dim = dims[1].item<int64_t>();
  s.seq_len = dims[2].item<int64_t>();
  s.epoch = dims[3].item<int64_t>();
  s.best_epoch = dims[4].item<int64_t>();
  s.stale_epochs = dims[5].item<int64_t>();
  if (m.in_dim <= 0 || m.out_dim <= 0 || s.seq_len <= 0) throw UserError(path + ": damaged: impossible dimensions in dims");
  s.best_score = read(archive, "best_score").item<double>();
  s.history_json = tensor_string(read(archive, "history_json"));
  s.optimizer = tensor_string(read(archive, "optimizer_name"));
  s.negative_cache = read(archive, "negative_cache");
  check_negative_cache(path, s.negative_cache);
  s.provenance_json = read_optional_string(archive, "provenance_json");
  s.results_json = read_optional_string(archive, "results_json");
  s.epoch_position_json = read_optional_string(archive, "epoch_position_json");
  m.config_json = read_optional_string(archive, "image_config_json");
  m.backbone = read_optional_string(archive, "backbone_torchscript");
  if (s.mid_epoch()) {
    s.epoch_order = read(archive, "epoch_order");
    s.chunk_triplets = read(archive, "chunk_triplets");
  }
  return {m, s};
}

// The model `record` describes, rebuilt, then its parameters and buffers loaded, each of the
// shape the rebuilt module has: Module::load would take any shape, and a stored weight of
// another shape than the record says is damage, not a model.
Model read_model(const std::string& path, InputArchive& archive, const ModelRecord& record, int64_t seq_len) {
  Model model = rebuild_model(record, seq_len, path);
  std::vector<std::vector<int64_t>> shapes;
  for (const torch::Tensor& t : model->parameters()) shapes.push_back(t.sizes().vec());
  for (const torch::Tensor& t : model->buffers()) shapes.push_back(t.sizes().vec());
  InputArchive model_archive;
  archive.read("model", model_archive);
  model->load(model_archive);
  size_t i = 0;
  for (const torch::Tensor& t : model->parameters()) {
    if (t.sizes().vec() != shapes[i++]) throw UserError(path + ": damaged: a stored weight's shape disagrees with dims");
  }
  for (const torch::Tensor& t : model->buffers()) {
    if (t.sizes().vec() != shapes[i++]) throw UserError(path + ": damaged: a stored buffer's shape disagrees with dims");
  }
  return model;
}

}  // namespace

void save_checkpoint(const std::string& path, const Model& model, torch::optim::Optimizer* optimizer,
                     const CheckpointState& state) {
  OutputArchive archive;
  OutputArchive model_archive;
  model->save(model_archive);
  archive.write("model", model_archive);
  if (optimizer) {
    OutputArchive optimizer_archive;
    optimizer->save(optimizer_archive);
    archive.write("optimizer", optimizer_archive);
  }
  write_state(archive, model->record(), state);
  save_with_checksums(path, archive);
}

LoadedCheckpoint load_checkpoint(const std::string& path) {
  InputArchive archive;
  LoadedCheckpoint out;
  out.integrity = open_checkpoint(path, archive);
  try {
    std::tie(out.record, out.state) = read_state(path, archive);
    out.model = read_model(path, archive, out.record, out.state.seq_len);
  } catch (const UserError&) {
    throw;
  } catch (const std::exception& e) {
    throw UserError(path + ": damaged or incomplete checkpoint: " + first_error_line(e));
  }
  return out;
}

LoadedCheckpoint load_model(const std::string& path, const torch::Device& device) {
  LoadedCheckpoint loaded = load_checkpoint(path);
  loaded.model->to(device);
  loaded.model->eval();
  return loaded;
}

SeqMatchTransform require_transform(const LoadedCheckpoint& loaded, const std::string& path, const std::string& use) {
  SeqMatchTransform transform = loaded.transform();
  if (!transform) {
    throw UserError(path + ": a " + choice_name(loaded.record.kind) + " checkpoint: " + use +
                    " takes a model.kind transform one");
  }
  return transform;
}

void load_optimizer_state(const std::string& path, torch::optim::Optimizer& optimizer) {
  InputArchive archive;
  open_checkpoint(path, archive);
  try {
    InputArchive optimizer_archive;
    archive.read("optimizer", optimizer_archive);
    optimizer.load(optimizer_archive);
  } catch (const std::exception& e) {
    throw UserError(path + ": checkpoint holds no usable optimiser state (cannot resume from it: " + first_error_line(e) + ")");
  }
}

void record_checkpoint_results(const std::string& path, const std::string& results_json) {
  InputArchive archive;
  open_checkpoint(path, archive);
  OutputArchive updated;
  try {
    copy_archive(archive, updated, {kMagic, "results_json", kChecksums, kChecksumsDigest});
  } catch (const std::exception& e) {
    throw UserError(path + ": damaged or incomplete checkpoint: " + first_error_line(e));
  }
  updated.write(kMagic, torch::tensor(kFormatVersion));
  updated.write("results_json", string_tensor(results_json));
  save_with_checksums(path, updated);
}

}  // namespace seqmatchnet
