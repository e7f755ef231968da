#pragma once
// A model's provenance as it travels: from the train run into its checkpoint, from the
// checkpoint into an export, and back out into the reports of eval and figures.

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "seqmatchnet/model/export.h"
#include "seqmatchnet/model/checkpoint.h"
#include "seqmatchnet/train/trainer.h"

namespace seqmatchnet {

// What a checkpoint keeps of the run's final evaluation: {"best_epoch", "val": RecallReport,
// "test": RecallReport} (absent splits left out).
std::string training_results_json(const TrainReport& report);

// After train_model: stores the final val/test recall of the best model in <run_dir>/checkpoints/best.pt,
// so that the checkpoint, and every export of it, says how good it was.
void record_training_results(const std::string& run_dir, const TrainReport& report);

// The attributes an export of `checkpoint` (read from `checkpoint_path`) carries: the training
// config and data hashes of its provenance, its val/test recall (results_json; else the val
// recall of its epoch in the history), and a provenance text naming the checkpoint file and
// its SHA-256.
ExportProvenance export_provenance(const LoadedCheckpoint& checkpoint, const std::string& checkpoint_path);

// The localisation radius (data.radius.eval, in position units) of a resolved training config:
// the YAML a checkpoint's provenance or an export's training_config holds. It is also the
// scale of the match confidence (eval/precision_recall.h), so a threshold read off the run's
// metrics.json holds for `match` only at this radius. nullopt when the text is empty or names
// no radius.
std::optional<double> config_eval_radius(const std::string& config_yaml);

// The radius a checkpoint was evaluated with: config_eval_radius of its provenance's config;
// nullopt when the checkpoint records none (format 1, written before provenance).
std::optional<double> checkpoint_eval_radius(const CheckpointState& state);

// What an eval-like run reports about its model, for metrics.json's "model":
//   {"checkpoint": path, "trained_on": one line, "training_data": {file: sha256},
//    "same_data_as_this_run": bool (the training's data files are among this run's inputs with
//    equal digests; for synthetic data, equal simulator options)}
// `run_provenance` is this run's provenance (record_run_provenance).
nlohmann::json model_origin_json(const std::string& checkpoint_path, const std::string& training_provenance,
                                 const nlohmann::json& run_provenance);

}  // namespace seqmatchnet
