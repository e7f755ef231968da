#include "seqmatchnet/report/html_page.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {
namespace report {

namespace {

// Plain, readable, printable: a narrow column of text, tables with light rules, figures at
// their natural size but never wider than the page.
constexpr const char* kStyle = R"(
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; color: #1d1d1f;
       max-width: 1000px; margin: 2em auto; padding: 0 1.5em; line-height: 1.45; background: #fff; }
h1 { font-size: 1.7em; margin-bottom: 0.1em; }
.subtitle { color: #666; margin-top: 0; font-family: ui-monospace, "DejaVu Sans Mono", monospace; font-size: 0.9em; }
nav { margin: 1em 0 2em; font-size: 0.95em; }
nav a { margin-right: 1.2em; color: #0b57d0; text-decoration: none; }
h2 { font-size: 1.3em; border-bottom: 1px solid #ddd; padding-bottom: 0.2em; margin-top: 2em; }
h3 { font-size: 1.05em; margin-top: 1.5em; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.92em; }
th, td { padding: 0.3em 0.8em; border-bottom: 1px solid #e5e5e5; text-align: left; vertical-align: top; }
th { background: #f5f5f7; font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; font-family: ui-monospace, "DejaVu Sans Mono", monospace; }
table.facts td:first-child { color: #555; white-space: nowrap; }
figure { margin: 1.2em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { color: #555; font-size: 0.9em; margin-top: 0.3em; }
details { margin: 0.8em 0; }
summary { cursor: pointer; font-weight: 600; }
pre { background: #f7f7f9; padding: 0.8em 1em; overflow-x: auto; font-size: 0.85em; line-height: 1.35; }
footer { margin-top: 3em; color: #888; font-size: 0.85em; }
)";

bool looks_numeric(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' || c == '/' || c == ' ' ||
          c == 'e' || c == '%'))
      return false;
  }
  return std::isdigit(static_cast<unsigned char>(s.back())) || s.back() == '%';
}

std::string anchor_of(size_t index) { return "s" + std::to_string(index + 1); }

std::string read_binary(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UserError(path + ": cannot read the figure for the report");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

}  // namespace

std::string escape_html(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string base64(const std::string& bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (static_cast<uint8_t>(bytes[i]) << 16) | (static_cast<uint8_t>(bytes[i + 1]) << 8) |
                       static_cast<uint8_t>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const uint32_t v = static_cast<uint8_t>(bytes[i]) << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const uint32_t v = (static_cast<uint8_t>(bytes[i]) << 16) | (static_cast<uint8_t>(bytes[i + 1]) << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

HtmlPage::HtmlPage(std::string title, std::string subtitle) : title_(std::move(title)), subtitle_(std::move(subtitle)) {}

void HtmlPage::heading(const std::string& text) {
  body_ += "<h2 id=\"" + anchor_of(sections_.size()) + "\">" + escape_html(text) + "</h2>\n";
  sections_.push_back(text);
}

void HtmlPage::subheading(const std::string& text) { body_ += "<h3>" + escape_html(text) + "</h3>\n"; }

void HtmlPage::paragraph(const std::string& text) { body_ += "<p>" + escape_html(text) + "</p>\n"; }

void HtmlPage::table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  std::string t = "<table>\n<tr>";
  for (const std::string& h : header) t += "<th>" + escape_html(h) + "</th>";
  t += "</tr>\n";
  for (const auto& row : rows) {
    t += "<tr>";
    for (size_t i = 0; i < std::max(header.size(), row.size()); ++i) {
      const std::string cell = i < row.size() ? row[i] : "";
      std::string text = escape_html(cell);
      for (size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at)) text.replace(at, 1, "<br>");
      t += (looks_numeric(cell) ? "<td class=\"num\">" : "<td>") + text + "</td>";
    }
    t += "</tr>\n";
  }
  body_ += t + "</table>\n";
}

void HtmlPage::facts(const std::vector<std::pair<std::string, std::string>>& rows) {
  std::string t = "<table class=\"facts\">\n";
  for (const auto& [key, value] : rows) t += "<tr><td>" + escape_html(key) + "</td><td>" + escape_html(value) + "</td></tr>\n";
  body_ += t + "</table>\n";
}

void HtmlPage::image_file(const std::string& path, const std::string& caption) {
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const char* mime = extension == ".png" ? "image/png" : extension == ".svg" ? "image/svg+xml" : nullptr;
  if (!mime) throw UserError(path + ": a report embeds .png or .svg figures only");
  body_ += "<figure><img alt=\"" + escape_html(caption) + "\" src=\"data:" + mime + ";base64," +
           base64(read_binary(path)) + "\"><figcaption>" + escape_html(caption) + "</figcaption></figure>\n";
}

void HtmlPage::preformatted(const std::string& text, const std::string& summary, bool open) {
  body_ += std::string(open ? "<details open>" : "<details>") + "<summary>" + escape_html(summary) + "</summary><pre>" +
           escape_html(text) + "</pre></details>\n";
}

std::string HtmlPage::html() const {
  std::string page = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
                     "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
                     escape_html(title_) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n<h1>" +
                     escape_html(title_) + "</h1>\n";
  if (!subtitle_.empty()) page += "<p class=\"subtitle\">" + escape_html(subtitle_) + "</p>\n";
  if (sections_.size() > 1) {
    page += "<nav>";
    for (size_t i = 0; i < sections_.size(); ++i)
      page += "<a href=\"#" + anchor_of(i) + "\">" + escape_html(sections_[i]) + "</a>";
    page += "</nav>\n";
  }
  return page + body_ + "<footer>Written by seqmatchnet. Self-contained: the figures are embedded in this file.</footer>\n</body>\n</html>\n";
}

}  // namespace report
}  // namespace seqmatchnet
