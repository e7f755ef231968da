// seqmatchnet report DIR: report.html, the run folder on one page (report/run_report.h). train,
// eval and figures write it themselves; this makes it again, e.g. for a run of an older build.

#include <iostream>

#include "apps/commands.h"
#include "seqmatchnet/report/run_report.h"

namespace seqmatchnet::cli {

void add_report_command(CLI::App& root, Action* selected) {
  auto dir = std::make_shared<std::string>();
  CLI::App* cmd = root.add_subcommand("report", "Write report.html into a train, eval or figures run folder: its "
                                                "results, training curve, figures, configuration and provenance "
                                                "on one self-contained page");
  cmd->add_option("dir", *dir, "Run folder (with metrics.json)")->required();
  cmd->callback([dir, selected] {
    *selected = [dir] {
      std::cout << report::write_run_report(*dir) << "\n" << std::flush;
      return 0;
    };
  });
}

}  // namespace seqmatchnet::cli
