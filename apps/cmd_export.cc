// seqmatchnet export --checkpoint FILE --out model.pt [--seq-len L]

#include <spdlog/spdlog.h>

#include "apps/commands.h"
#include "seqmatchnet/model/export.h"
#include "seqmatchnet/experiment/model_provenance.h"
#include "seqmatchnet/train/checkpoint.h"

namespace seqmatchnet::cli {

namespace {

struct ExportArgs {
  std::string checkpoint;
  std::string out;
  int64_t seq_len = 0;
};

int run_export(const ExportArgs& a) {
  LoadedCheckpoint loaded = load_model(a.checkpoint, torch::kCPU);
  const int64_t seq_len = a.seq_len > 0 ? a.seq_len : loaded.state.seq_len;
  export_torchscript(loaded.model, seq_len, a.out, export_provenance(loaded, a.checkpoint));
  spdlog::info("wrote {} ({} -> {} dims, seq_len {}): torch.jit.load(\"{}\") in Python, torch::jit::load in C++",
               a.out, loaded.state.in_dim, loaded.state.out_dim, seq_len, a.out);
  return 0;
}

}  // namespace

void add_export_command(CLI::App& root, Action* selected) {
  auto a = std::make_shared<ExportArgs>();
  CLI::App* cmd = root.add_subcommand("export", "Export a checkpoint as a self-contained TorchScript file");
  cmd->add_option("--checkpoint", a->checkpoint, "Checkpoint (.pt from train)")->required();
  cmd->add_option("--out", a->out, "TorchScript file to write (model.pt)")->required();
  cmd->add_option("--seq-len", a->seq_len, "Sequence length stored for match() (default: training's)")
      ->check(CLI::PositiveNumber);
  cmd->callback([a, selected] { *selected = [a] { return run_export(*a); }; });
}

}  // namespace seqmatchnet::cli
