// seqmatchnet: train, evaluate, match and export SeqMatchNet transforms of VPR descriptors.

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <c10/util/Exception.h>
#include <spdlog/spdlog.h>

#include "apps/commands.h"
#include "seqmatchnet/common/allocator.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/run_folder.h"
#include "seqmatchnet/distributed/communicator.h"
#include "seqmatchnet/provenance/build_info.h"
#include "seqmatchnet/provenance/host_info.h"
#include "seqmatchnet/provenance/runtime_info.h"

namespace {

// `seqmatchnet --version`: what a bug report needs, the facts `info` records for every run.
std::string version_text() {
  using namespace seqmatchnet;
  const BuildInfo& b = build_info();
  const RuntimeInfo r = runtime_info();
  return "seqmatchnet " + version_line() + ", " + b.build_type + " build, " + b.compiler + "\n" +
         "LibTorch " + r.libtorch + ", BLAS: " + r.blas + ", devices: " + device_support() + "\n" +
         cli::ros_node_support();
}

// "train, eval, ... or info": the commands registered with `app` (or a command's subcommands), in order.
std::string command_list(CLI::App& app) {
  const std::vector<CLI::App*> commands = app.get_subcommands([](CLI::App*) { return true; });
  std::string out;
  for (size_t i = 0; i < commands.size(); ++i) {
    out += (i == 0 ? "" : i + 1 == commands.size() ? " or " : ", ") + commands[i]->get_name();
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace seqmatchnet;
  keep_freed_memory_for_reuse();
  set_command_line(argc, argv);  // for every run folder's provenance.json
  CLI::App app{"seqmatchnet: visual place recognition by sequence matching, with models (descriptor transforms, "
               "CNNs, TorchScript backbones) trained for it (SeqMatchNet, Garg et al., CoRL 2021)"};
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "More log output");
  app.set_version_flag("--version", version_text, "Print the version, git commit, build type, LibTorch, BLAS and devices");
  cli::Action selected;
  cli::add_train_command(app, &selected);
  cli::add_eval_command(app, &selected);
  cli::add_match_command(app, &selected);
  cli::add_export_command(app, &selected);
  cli::add_synth_command(app, &selected);
  cli::add_bench_command(app, &selected);
  cli::add_reproduce_command(app, &selected);
  cli::add_figures_command(app, &selected);
  cli::add_info_command(app, &selected);
  cli::add_report_command(app, &selected);
  cli::add_describe_command(app, &selected);
  cli::add_dataset_command(app, &selected);
  cli::add_map_command(app, &selected);
  cli::add_localize_command(app, &selected);
  cli::add_ros_command(app, &selected);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // CLI11 reports an unknown command word as "A subcommand is required": name the word, and the
    // commands there are, at the level it was missing (`seqmatchnet` or `seqmatchnet dataset`).
    CLI::App* level = &app;  // the deepest command parsed
    std::string path = "seqmatchnet";
    while (!level->get_subcommands().empty()) {
      level = level->get_subcommands().front();
      path += " " + level->get_name();
    }
    const std::vector<CLI::App*> choices = level->get_subcommands([](CLI::App*) { return true; });
    if (level->get_subcommands().empty() && !choices.empty()) {
      // The word right after the deepest command's name, when it is no option, is the one CLI11
      // did not know ("seqmatchnet frobnicate", "seqmatchnet dataset imgs").
      int at = 1;
      if (level != &app) {
        while (at < argc && argv[at] != level->get_name()) ++at;
        ++at;
      }
      while (level == &app && at < argc && argv[at][0] == '-') ++at;  // -v before the command
      const char* word = at < argc && argv[at][0] != '-' ? argv[at] : nullptr;
      if (word) {
        std::fprintf(stderr, "seqmatchnet: error: %s: unknown %s (expected %s; see %s --help)\n", word,
                     level == &app ? "command" : "subcommand", command_list(*level).c_str(), path.c_str());
      } else {
        std::fprintf(stderr, "seqmatchnet: error: %s: expected a subcommand: %s (see %s --help)\n", path.c_str(),
                     command_list(*level).c_str(), path.c_str());
      }
      return kUserErrorExitCode;
    }
    std::fprintf(stderr, "seqmatchnet: error: %s (see %s --help)\n", e.what(), path.c_str());
    return kUserErrorExitCode;
  }
  configure_console_logging(verbose);
  try {
    return selected();
  } catch (const UserError& e) {
    std::fprintf(stderr, "seqmatchnet: error: %s\n", e.what());
    return kUserErrorExitCode;
  } catch (const DistributedError& e) {  // a lost peer or a rendezvous that did not complete
    std::fprintf(stderr, "seqmatchnet: error: %s\n", e.what());
    return 1;
  } catch (const c10::Error& e) {
    std::fprintf(stderr, "seqmatchnet: internal error: %s\n", e.what_without_backtrace());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "seqmatchnet: internal error: %s\n", e.what());
    return 1;
  }
}
