#include "seqmatchnet/localize/frame_names.h"

#include <fstream>

#include <fmt/format.h>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

std::vector<std::string> read_frame_names(const std::string& file, int64_t frames, const std::string& of) {
  std::vector<std::string> names;
  if (file.empty()) {
    for (int64_t i = 0; i < frames; ++i) names.push_back(std::to_string(i));
    return names;
  }
  std::ifstream in(file);
  if (!in) throw UserError(file + ": cannot read");
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    names.push_back(line);
  }
  if (static_cast<int64_t>(names.size()) != frames) {
    throw UserError(fmt::format("{} has {} lines, expected one per frame of {} ({})", file, names.size(), of, frames));
  }
  return names;
}

}  // namespace seqmatchnet
