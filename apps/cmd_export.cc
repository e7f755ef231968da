// seqmatchnet export --checkpoint FILE --out model.pt [--seq-len L]
// seqmatchnet export --fixed smoothing|delta --dim D --seq-len L --out model.pt

#include <spdlog/spdlog.h>

#include "apps/commands.h"
#include "seqmatchnet/experiment/model_provenance.h"
#include "seqmatchnet/model/checkpoint.h"
#include "seqmatchnet/model/export_model.h"
#include "seqmatchnet/model/sequence_descriptor.h"

namespace seqmatchnet::cli {

namespace {

struct ExportArgs {
  std::string checkpoint;
  std::string out;
  int64_t seq_len = 0;
  std::string fixed;  // smoothing | delta: a descriptor without parameters, no checkpoint
  int64_t dim = 0;
};

int run_fixed_export(const ExportArgs& a) {
  const ModelKind kind = parse_choice_or_throw<ModelKind>(a.fixed, "--fixed");
  if (!is_fixed_kind(kind)) throw UserError("--fixed: expected smoothing or delta (learnt kinds export from --checkpoint), got '" + a.fixed + "'");
  if (!a.checkpoint.empty()) throw UserError("--fixed: " + a.fixed + " has no parameters: drop --checkpoint");
  if (a.dim <= 0 || a.seq_len <= 0) throw UserError("--fixed: needs --dim D and --seq-len L (both >= 1)");
  export_model(SequenceDescriptor(kind, a.dim, 0, 1, a.seq_len), a.seq_len, a.out);
  spdlog::info("wrote {} ({}, {} dims, seq_len {})", a.out, a.fixed, a.dim, a.seq_len);
  return 0;
}

int run_export(const ExportArgs& a) {
  if (!a.fixed.empty()) return run_fixed_export(a);
  if (a.checkpoint.empty()) throw UserError("--checkpoint: required (or --fixed smoothing|delta)");
  const LoadedCheckpoint loaded = load_model(a.checkpoint, torch::kCPU);
  const int64_t seq_len = a.seq_len > 0 ? a.seq_len : loaded.state.seq_len;
  spdlog::info("{}", export_model(loaded.model, seq_len, a.out, export_provenance(loaded, a.checkpoint)));
  return 0;
}

}  // namespace

void add_export_command(CLI::App& root, Action* selected) {
  auto a = std::make_shared<ExportArgs>();
  CLI::App* cmd = root.add_subcommand("export", "Export a checkpoint (or a fixed sequence descriptor) as a self-contained TorchScript file");
  cmd->add_option("--checkpoint", a->checkpoint, "Checkpoint (.pt from train)");
  cmd->add_option("--out", a->out, "TorchScript file to write (model.pt)")->required();
  cmd->add_option("--seq-len", a->seq_len, "Sequence length stored for match() (default: training's)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--fixed", a->fixed, "Export the parameter-free descriptor smoothing or delta instead of a checkpoint");
  cmd->add_option("--dim", a->dim, "--fixed: descriptor dimension D")->check(CLI::PositiveNumber);
  cmd->callback([a, selected] { *selected = [a] { return run_export(*a); }; });
}

}  // namespace seqmatchnet::cli
