#pragma once
// Training checkpoints: the model, the optimiser, everything needed to resume exactly, and
// where the model came from.
//
// A checkpoint is a LibTorch archive (torch::serialize) holding the transform's parameters
// ("model/..."), the optimiser's state ("optimizer/..."), and metadata tensors. It is written to
// a temporary name and renamed, so a kill never leaves a broken file.
//
// Integrity (format 2): the archive also holds "checksums", a JSON table of one SHA-256 per
// entry (train/archive_digest.h: every tensor, every optimiser value, every metadata entry),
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

#include "seqmatchnet/model/sequence_descriptor.h"
#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {

struct CheckpointState {
  std::string model_kind = "transform";  // transform | seqnet | cnn | image_model (entry "model_kind"; absent = transform)
  int64_t kernel_size = 1;       // seqnet: the Conv1d's temporal width w
  int64_t in_dim = 0;            // descriptor dimension D
  int64_t out_dim = 0;           // output dimension
  int64_t seq_len = 1;           // training sequence length (the export's default L)
  int64_t epoch = 0;             // epochs completed
  double best_score = -1.0;      // the best epoch's val PR-AUC (train/best_epoch.h; -1: no val)
  int64_t best_epoch = -1;       // epoch (1-based) of best_score
  int64_t stale_epochs = 0;      // epochs since the best epoch (early stopping)
  std::string rng_state;         // the trainer's std::mt19937_64, serialised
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
  // Image models (model/image_encoders.h): what rebuilds the module before its parameters load;
  // the TorchScript backbone's file travels inside the checkpoint, so eval, export and resume
  // need no other file.
  std::string image_config_json;  // entry "image_config_json"
  std::string backbone_bytes;     // entry "backbone_torchscript" (uint8), image_model only
};

// Writes `model`, `optimizer` (may be null) and `state` to `path` atomically, with checksums.
// `model` is a transform or an image model (its kind and record are written with it).
void save_checkpoint(const std::string& path, FrameEncoder model, torch::optim::Optimizer* optimizer,
                     const CheckpointState& state);
// The same for a SeqNet (state.model_kind "seqnet"): its parameters as "model/conv.weight",
// "model/conv.bias", the kind and kernel width as entries "model_kind" and "kernel_size".
void save_checkpoint(const std::string& path, SequenceDescriptor model, torch::optim::Optimizer* optimizer,
                     const CheckpointState& state);

// What load_checkpoint found out about the file itself.
struct CheckpointIntegrity {
  int64_t format_version = 0;  // 1: no checksums; 2: checksummed
  bool verified = false;       // every entry matched its checksum
  int64_t entries = 0;         // entries the checksums cover
};

struct LoadedCheckpoint {
  FrameEncoder model{nullptr};                    // model_kind transform, cnn or image_model
  // `model` as the transform it is; empty for the other kinds.
  SeqMatchTransform transform() const {
    auto t = std::dynamic_pointer_cast<SeqMatchTransformImpl>(model.is_empty() ? nullptr : model.ptr());
    return t ? SeqMatchTransform(t) : SeqMatchTransform(nullptr);
  }
  SequenceDescriptor sequence_model{nullptr};     // model_kind seqnet (then `model` is empty)
  CheckpointState state;
  CheckpointIntegrity integrity;
};

// Reads and verifies a checkpoint written by save_checkpoint (model on the CPU). One-line
// UserError naming the file when it is missing, damaged (checksum mismatch, truncated, zip
// garbage), a TorchScript export, or another program's .pt.
LoadedCheckpoint load_checkpoint(const std::string& path);

// The one way to load a trained model for use: the checkpoint at `path` (load_checkpoint), its
// transform moved to `device` and in eval mode. Used by eval, match, export, figures, reproduce
// and the trainer's final evaluation.
LoadedCheckpoint load_model(const std::string& path, const torch::Device& device);

// The transform of `loaded`; UserError("<path>: a seqnet checkpoint: <use> takes a
// model.kind transform one") for a SeqNet.
SeqMatchTransform require_transform(const LoadedCheckpoint& loaded, const std::string& path, const std::string& use);

// The per-frame model of `loaded` (transform, cnn or image_model); UserError for a SeqNet.
FrameEncoder require_frame_model(const LoadedCheckpoint& loaded, const std::string& path, const std::string& use);

// Restores the optimiser state stored in `path` into `optimizer` (built over the loaded model's
// parameters, of the kind state.optimizer names). Verifies the file again; one-line UserError
// when it is damaged or holds no usable optimiser state.
void load_optimizer_state(const std::string& path, torch::optim::Optimizer& optimizer);

// Re-saves the checkpoint at `path` with state.results_json = `results_json`, every other entry
// kept as it is (the file is verified first, and written atomically with fresh checksums).
void record_checkpoint_results(const std::string& path, const std::string& results_json);

}  // namespace seqmatchnet
