#include "seqmatchnet/localize/row_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

namespace {

std::string number(double v) { return std::isnan(v) ? "" : fmt::format("{}", v); }
std::string number32(double v) { return std::isnan(v) ? "" : fmt::format("{}", static_cast<float>(v)); }

std::string quoted(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
nlohmann::json json_number32(double v) {
  return std::isfinite(v) ? nlohmann::json(static_cast<float>(v)) : nlohmann::json(nullptr);
}

}  // namespace

std::string csv_header(int64_t top_k) {
  std::string h =
      "frame,name,time,state,search,window,reference,reference_name,x,y,lat,lon,distance,confidence,accepted,latency_ms,"
      "spread_xx,spread_xy,spread_yy,near_best";
  for (int64_t r = 1; r <= top_k; ++r) h += fmt::format(",top{0}_reference,top{0}_distance", r);
  return h + ",error";
}

std::string csv_line(const LocalizedFrame& row, int64_t top_k) {
  const bool skipped = row.state == LocalizerState::kSkipped;
  std::string s = fmt::format("{},{},{},{},", row.frame, quoted(row.name), number(row.time), choice_name(row.state));
  if (skipped) {
    s += std::string(16, ',');
  } else {
    s += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{:.3f},{},{},{},{},", choice_name(row.search), row.window,
                     row.reference, quoted(row.reference_name), number(row.x), number(row.y), number(row.lat),
                     number(row.lon), number32(row.distance), number32(row.confidence), row.accepted ? 1 : 0,
                     row.latency_ms, number(row.spread_xx), number(row.spread_xy), number(row.spread_yy), row.near_best);
  }
  for (int64_t r = 0; r < top_k; ++r) {
    const bool has = r < static_cast<int64_t>(row.top_references.size());
    s += has ? fmt::format("{},{},", row.top_references[static_cast<size_t>(r)],
                           number32(row.top_distances[static_cast<size_t>(r)]))
             : std::string(",,");
  }
  return s + quoted(row.error);
}

std::string jsonl_line(const LocalizedFrame& row) {
  nlohmann::json j;
  j["frame"] = row.frame;
  j["name"] = row.name;
  j["time"] = json_number(row.time);
  j["state"] = choice_name(row.state);
  if (row.state == LocalizerState::kSkipped) {
    j["error"] = row.error;
    return j.dump();
  }
  j["search"] = choice_name(row.search);
  j["window"] = row.window;
  j["reference"] = row.reference;
  j["reference_name"] = row.reference_name;
  j["x"] = json_number(row.x);
  j["y"] = json_number(row.y);
  j["lat"] = json_number(row.lat);
  j["lon"] = json_number(row.lon);
  j["distance"] = json_number32(row.distance);
  j["confidence"] = json_number32(row.confidence);
  j["accepted"] = row.accepted;
  j["latency_ms"] = std::round(row.latency_ms * 1000) / 1000;
  j["spread_xx"] = json_number(row.spread_xx);
  j["spread_xy"] = json_number(row.spread_xy);
  j["spread_yy"] = json_number(row.spread_yy);
  j["near_best"] = row.near_best;
  if (!row.top_references.empty()) {
    j["top_references"] = row.top_references;
    nlohmann::json distances = nlohmann::json::array();
    for (double d : row.top_distances) distances.push_back(json_number32(d));
    j["top_distances"] = distances;
  }
  return j.dump();
}

RowWriter::RowWriter(const std::string& path, int64_t top_k) : path_(path), top_k_(top_k) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".csv" && ext != ".jsonl") throw UserError(path + ": expected an output file ending in .csv or .jsonl");
  jsonl_ = ext == ".jsonl";
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw write_error(path, errno);
  if (!jsonl_) write_line(csv_header(top_k_));
}

RowWriter::~RowWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void RowWriter::write(const LocalizedFrame& row) {
  write_line(jsonl_ ? jsonl_line(row) : csv_line(row, top_k_));
  ++rows_;
}

void RowWriter::write_line(const std::string& line) {
  const std::string text = line + "\n";
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw write_error(path_, errno);
    done += static_cast<size_t>(n);
  }
}

}  // namespace seqmatchnet
