#include "seqmatchnet/localize/map_report.h"

#include <filesystem>

#include <fmt/format.h>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/plot/line_plot.h"
#include "seqmatchnet/report/html_page.h"

namespace seqmatchnet {

namespace {

std::string input_text(const MapManifest& m) {
  switch (m.input.kind) {
    case MapInputKind::kPatchnorm:
      return fmt::format("patch-normalised {}x{} thumbnails, patches of {} ({}-D)", m.input.width, m.input.height,
                         m.input.patch, m.input.dim);
    case MapInputKind::kPixels:
      return fmt::format("{}x{} pixels, {} channel{}", m.input.width, m.input.height, m.input.channels,
                         m.input.channels == 1 ? "" : "s");
    case MapInputKind::kDescriptors:
      return fmt::format("{}-D descriptors made elsewhere (queries must be descriptors of that kind)", m.input.dim);
  }
  return "";
}

std::string velocities_text(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + fmt::format("{:g}", x);
  return s;
}

}  // namespace

void write_map_report(const std::string& path, const MapManifest& m, const std::string& scratch_dir) {
  report::HtmlPage page("map", m.provenance.value("reference", nlohmann::json::object()).value("source", ""));
  page.heading("The map");
  page.facts({{"frames", std::to_string(m.frames)},
              {"model", choice_name(m.model) + (m.model == MapModelKind::kNone ? "" : " (model.pt)")},
              {"frame input", input_text(m)},
              {"embedded dimension", std::to_string(m.dim) + " (" + choice_name(m.embedding_precision) + ")"},
              {"sequence length L", std::to_string(m.seq_len)},
              {"velocities", velocities_text(m.velocities)},
              {"positions", m.utm_zone != 0 ? fmt::format("UTM zone {}{} (lat / lon known)", m.utm_zone, m.north ? "N" : "S")
                                            : fmt::format("{}-D, no UTM zone", m.position_dims)},
              {"localisation radius", fmt::format("{:g}", m.radius)},
              {"timestamps", m.has_timestamps ? "yes" : "no"}});
  page.heading("Calibration");
  std::vector<std::vector<std::string>> rows;
  std::vector<plot::Series> curves;
  for (const auto& [mode, c] : {std::pair<std::string, const MapCalibration&>{"track", m.track}, {"global", m.global}}) {
    if (!c.calibrated) {
      rows.push_back({mode, "not calibrated", "", "", "", ""});
      continue;
    }
    rows.push_back({mode, fmt::format("{:.3f}", c.target_precision),
                    c.threshold < 0 ? "none reached" : fmt::format("{:.4f}", c.threshold), fmt::format("{:.3f}", c.precision),
                    fmt::format("{:.3f}", c.recall), fmt::format("{} of {}", c.accepted, c.frames)});
    if (!c.curve_recall.empty()) curves.push_back({mode, c.curve_recall, c.curve_precision});
  }
  page.table({"search", "target precision", "threshold", "precision", "recall", "accepted"}, rows);
  const std::string& query = m.global.calibrated ? m.global.query : m.track.query;
  if (!query.empty()) page.paragraph("Calibration drive: " + query + ".");
  if (!curves.empty()) {
    const std::string png = (std::filesystem::path(scratch_dir) / ".calibration-pr.png").string();
    plot::LinePlotOptions options;
    options.title = "Calibration: accepted matches by confidence";
    options.x_label = "recall";
    options.y_label = "precision";
    options.y_range = {{0.0, 1.0}};
    plot::write_line_plot(png, curves, options);
    page.image_file(png, "Precision against recall of the calibration drive's matches, accepted in order of confidence");
    std::error_code ignored;
    std::filesystem::remove(png, ignored);
  }
  page.heading("Provenance");
  page.preformatted(m.provenance.dump(2), "provenance", true);
  write_text_file(path, page.html());
}

}  // namespace seqmatchnet
