#pragma once
// A self-contained HTML page: headings, paragraphs, tables, figures and preformatted text, with
// the figures embedded as data: URIs and the style sheet inline, so that the one file can be
// mailed, attached to a paper's review or opened years later with nothing beside it. No
// JavaScript and no external asset: a browser shows it as it is, offline.
//
//   report::HtmlPage page("demo: train", "runs/demo");
//   page.heading("Results");
//   page.table({"", "R@1", "R@5"}, {{"raw", "0.41", "0.62"}, {"trained", "0.78", "0.90"}});
//   page.image_file("runs/demo/pr_curve.png", "Precision-recall on the test split");
//   page.preformatted(config_yaml, "config.yaml");
//   write_text_file("runs/demo/report.html", page.html());

#include <string>
#include <utility>
#include <vector>

namespace seqmatchnet {
namespace report {

// `text` with &, <, >, " and ' replaced by their entities.
std::string escape_html(const std::string& text);

// Standard base64 (RFC 4648, with padding) of `bytes`.
std::string base64(const std::string& bytes);

class HtmlPage {
 public:
  // `title` is the page's heading and window title; `subtitle` a line under it (e.g. the folder).
  HtmlPage(std::string title, std::string subtitle = "");

  void heading(const std::string& text);     // a section: <h2>, also listed in the page's contents
  void subheading(const std::string& text);  // <h3>
  void paragraph(const std::string& text);   // escaped text
  // A table; `header` names the columns, each row has as many cells (shorter rows are padded).
  // Cells that look like numbers are right-aligned; a newline in a cell breaks its line.
  void table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);
  // Two columns, key and value: facts such as the build or the machine.
  void facts(const std::vector<std::pair<std::string, std::string>>& rows);
  // The PNG or SVG file embedded as a data: URI with `caption` under it. Throws UserError naming
  // `path` when it cannot be read or is neither .png nor .svg.
  void image_file(const std::string& path, const std::string& caption);
  // Preformatted text (a configuration, a log) folded under `summary`, open or closed.
  void preformatted(const std::string& text, const std::string& summary, bool open = false);

  // The whole document.
  std::string html() const;

 private:
  std::string title_, subtitle_;
  std::vector<std::string> sections_;  // the headings, for the contents line
  std::string body_;
};

}  // namespace report
}  // namespace seqmatchnet
