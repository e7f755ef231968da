// seqmatchnet reproduce SUITE [--synthetic] [--out DIR] [--release-root DIR] [--set key=value]...

#include <iostream>

#include <spdlog/spdlog.h>

#include "apps/commands.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/stop_request.h"
#include "seqmatchnet/runtime/device.h"
#include "seqmatchnet/reproduce/runner.h"
#include "seqmatchnet/reproduce/suite.h"
#include "seqmatchnet/reproduce/table.h"

namespace seqmatchnet::cli {

namespace {

struct ReproduceArgs {
  std::string suite;
  ReproduceOptions options;
  int64_t threads = 0;
};

int run_reproduce(ReproduceArgs args) {
  const Suite suite = load_suite(args.suite);
  if (args.options.out.empty()) args.options.out = "runs/" + suite.name + (args.options.synthetic ? "-synthetic" : "");
  configure_threads(args.threads);
  spdlog::info("{}: {} rows x {} columns, output {}", args.suite, suite.rows.size(), suite.columns.size(),
               args.options.out);
  install_stop_handlers();  // SIGTERM / Ctrl-C: the running training saves its position first
  ReproduceReport report;
  try {
    report = run_suite(suite, args.options);
  } catch (const Interrupted& e) {
    spdlog::warn("{}; run the same command again to continue", e.what());
    return kInterruptedExitCode;
  }
  write_suite_outputs(suite, report, args.options.out);
  std::cout << format_table_markdown(suite, report) << std::flush;
  spdlog::info("table in {}/table.md and table.csv, Recall@N plots in {}/figures", args.options.out, args.options.out);
  return 0;
}

}  // namespace

void add_reproduce_command(CLI::App& root, Action* selected) {
  auto a = std::make_shared<ReproduceArgs>();
  CLI::App* cmd = root.add_subcommand("reproduce", "Run a suite of the paper (configs/paper/*.yaml): every cell, "
                                                   "then the table beside the published numbers");
  cmd->add_option("suite", a->suite, "Suite YAML file (configs/paper/table1.yaml, ...)")->required();
  cmd->add_flag("--synthetic", a->options.synthetic, "Replace every dataset by its stand-in (configs/paper/stand-ins)");
  cmd->add_option("--out", a->options.out, "Output folder (default runs/<suite>[-synthetic]); finished cells there are kept");
  cmd->add_option("--release-root", a->options.release_root, "Root of the authors' data release (default: the suite's)");
  cmd->add_option("--set", a->options.overrides, "Override a config key in every cell: --set train.epochs=2 (repeatable)")
      ->allow_extra_args(false);
  cmd->add_option("--threads", a->threads, "CPU threads (0 = every core)")->capture_default_str();
  cmd->callback([a, selected] { *selected = [a] { return run_reproduce(*a); }; });
}

}  // namespace seqmatchnet::cli
