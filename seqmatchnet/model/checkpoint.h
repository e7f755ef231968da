#pragma once
// Training checkpoints: the model, the optimiser, everything needed to resume exactly, and
// where the model came from.
//
// A checkpoint is a LibTorch archive (torch::serialize) holding the model's parameters and
// buffers ("model/...") and record (model/model.h's ModelRecord), the optimiser's state
// ("optimizer/..."), and metadata tensors; the same layout for every model kind. It is written to
// a temporary name and renamed, so a kill never leaves a broken file.
//
// Integrity (format 2): the archive also holds "checksums", a JSON table of one SHA-256 per
// entry (model/archive_digest.h: every tensor, every optimiser value, every metadata entry),
// and "checksums_sha256", the digest of that table. LibTorch's loader checks none of the zip's
// CRCs, so a flipped byte in a stored weight would otherwise load silently; every load here
// verifies the table and throws UserError("<file>: damaged: checksum mismatch in
// model.linear.weight") on any difference. eval, match, export, figures, --resume and
// reproduce all load through load_checkpoint, so all of them refuse a damaged file.
// Format 1 checkpoints (written before checksums) still load, with a warning that they cannot
// be verified: refusing them would strand every earlier run, and a robot loads exports, which
// are verified the same way (model/export.h).

#include <optional>
#include <string>

#include <torch/torch.h>

#include "seqmatchnet/model/model.h"
#include "seqmatchnet/model/sequence_descriptor.h"
#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {

// What a checkpoint holds besides the model: the training run's state. The model's own record
// (kind, dimensions, what rebuilds it) is the model's (ModelRecord), written from it.
struct CheckpointState {
  int64_t seq_len = 1;           // training sequence length (the export's default L)
  int64_t epoch = 0;             // epochs completed
  double best_score = -1.0;      // the best epoch's val PR-AUC (train/best_epoch.h; -1: no val)
  int64_t best_epoch = -1;       // epoch (1-based) of best_score
  int64_t stale_epochs = 0;      // epochs since the best epoch (early stopping)
  std::string history_json;      // per-epoch history so far (JSON array)
  std::string optimizer;         // sgd | adam: which optimiser state is stored
  torch::Tensor negative_cache;  // the miner's per-query negatives (NegativeMiner::export_cache)

  // Where a stop request interrupted epoch `epoch + 1` (trainer.cc); all empty when the
  // checkpoint was written at the end of an epoch.
  torch::Tensor epoch_order;        // [Q] int64: that epoch's shuffled order of training queries
  torch::Tensor chunk_triplets;     // the current chunk's mined triplets, flattened
  std::string epoch_position_json;  // {"chunk_start", "next_batch", "loss_sum", "steps", ...}
  bool mid_epoch() const { return !epoch_position_json.empty(); }
  std::string provenance_json;   // the training run's provenance with its config_yaml
                                 // (provenance/run_provenance.h); "" = not recorded (format 1)
  std::string results_json;      // final Recall@N of this model, {"val": {...}, "test": {...}}
                                 // (RecallReport::to_json); "" = not evaluated yet
};

// Writes `model` (its parameters and buffers as "model/...", its record as the entries
// "model_kind", "kernel_size", "dims", "image_config_json" and "backbone_torchscript"; a
// transform writes no "model_kind", as checkpoints always had), `optimizer` (may be null) and
// `state` to `path` atomically, with checksums. A TorchScript backbone's file travels inside the
// checkpoint, so eval, export and resume need no other file.
void save_checkpoint(const std::string& path, const Model& model, torch::optim::Optimizer* optimizer,
                     const CheckpointState& state);

// What load_checkpoint found out about the file itself.
struct CheckpointIntegrity {
  int64_t format_version = 0;  // 1: no checksums; 2: checksummed
  bool verified = false;       // every entry matched its checksum
  int64_t entries = 0;         // entries the checksums cover
};

struct LoadedCheckpoint {
  Model model{nullptr};  // rebuilt from `record`, its parameters loaded
  ModelRecord record;    // what the file says the model is
  CheckpointState state;
  CheckpointIntegrity integrity;

  // `model` as the family it is, or empty (model/model.h).
  FrameEncoder frame_encoder() const { return as_frame_encoder(model); }
  SequenceDescriptor sequence_descriptor() const { return as_sequence_descriptor(model); }
  // `model` as the transform it is; empty for the other kinds.
  SeqMatchTransform transform() const {
    auto t = std::dynamic_pointer_cast<SeqMatchTransformImpl>(model.is_empty() ? nullptr : model.ptr());
    return t ? SeqMatchTransform(t) : SeqMatchTransform(nullptr);
  }
};

// Reads and verifies a checkpoint written by save_checkpoint (model on the CPU). One-line
// UserError naming the file when it is missing, damaged (checksum mismatch, truncated, zip
// garbage), a TorchScript export, or another program's .pt.
LoadedCheckpoint load_checkpoint(const std::string& path);

// The one way to load a trained model for use: the checkpoint at `path` (load_checkpoint), its
// model moved to `device` and in eval mode. Used by eval, match, export, figures, reproduce and
// the trainer's final evaluation.
LoadedCheckpoint load_model(const std::string& path, const torch::Device& device);

// The transform of `loaded`; UserError("<path>: a seqnet checkpoint: <use> takes a
// model.kind transform one") for any other kind.
SeqMatchTransform require_transform(const LoadedCheckpoint& loaded, const std::string& path, const std::string& use);

// Restores the optimiser state stored in `path` into `optimizer` (built over the loaded model's
// parameters, of the kind state.optimizer names). Verifies the file again; one-line UserError
// when it is damaged or holds no usable optimiser state.
void load_optimizer_state(const std::string& path, torch::optim::Optimizer& optimizer);

// Re-saves the checkpoint at `path` with state.results_json = `results_json`, every other entry
// kept as it is (the file is verified first, and written atomically with fresh checksums).
void record_checkpoint_results(const std::string& path, const std::string& results_json);

}  // namespace seqmatchnet
