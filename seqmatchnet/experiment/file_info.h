#pragma once
// `seqmatchnet info`: what a checkpoint, a TorchScript export or a run folder is, what trained
// it, how good it was and whether its checksums hold.
//
// file_info() returns a JSON object (what `info --json` prints):
//   kind        "checkpoint" | "export" | "run folder"
//   file        the path given; bytes and sha256 of a file
//   checksum    "verified" | "none" (a file written before checksums) | "damaged: <what>"
//   model       {in_dim, out_dim, seq_len} and, for checkpoints, epoch, best_epoch, optimizer
//   trained_on  one line (provenance/run_provenance.h: trained_on_line)
//   training    the training run's provenance: command_line, started_at, software, data,
//               inputs [{role, path, bytes, sha256, ...}]
//   results     {"val": {"1": r, ...}, "test": {...}}: Recall@N of the model, where known
// and for a run folder: command, provenance, metrics (the recall blocks of metrics.json),
// inputs (each with "status": unchanged | changed | missing, by size and modification time),
// checkpoints [{file, epoch, checksum}].
// A damaged file is one-line UserError ("<file>: damaged: checksum mismatch in
// model.linear.weight"); a run folder with a damaged checkpoint is described, with that line
// under "damaged".

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace seqmatchnet {

nlohmann::json file_info(const std::string& path);

// A few readable lines of file_info()'s object, each ending in '\n'.
std::string format_file_info(const nlohmann::json& info);

}  // namespace seqmatchnet
