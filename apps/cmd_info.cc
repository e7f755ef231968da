// seqmatchnet info FILE [--json]: what a checkpoint, export or run folder is and where it came from.

#include <iostream>

#include "apps/commands.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/experiment/file_info.h"

namespace seqmatchnet::cli {

namespace {

struct InfoArgs {
  std::string path;
  bool json = false;
};

int run_info(const InfoArgs& a) {
  const nlohmann::json d = file_info(a.path);
  std::cout << (a.json ? d.dump(2) + "\n" : format_file_info(d)) << std::flush;
  // A run folder is described even when one of its checkpoints is damaged; the exit code and
  // the last line still say so.
  if (d.contains("damaged")) throw UserError(d["damaged"].get<std::string>());
  return 0;
}

}  // namespace

void add_info_command(CLI::App& root, Action* selected) {
  auto a = std::make_shared<InfoArgs>();
  CLI::App* cmd = root.add_subcommand("info", "What a checkpoint, TorchScript export or run folder holds: dimensions, "
                                              "training data and hashes, recall, checksum status");
  cmd->add_option("path", a->path, "Checkpoint (.pt), export (.pt) or run folder")->required();
  cmd->add_flag("--json", a->json, "Print the description as JSON (for scripts)");
  cmd->callback([a, selected] { *selected = [a] { return run_info(*a); }; });
}

}  // namespace seqmatchnet::cli
