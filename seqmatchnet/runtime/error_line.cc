#include "seqmatchnet/runtime/error_line.h"

#include <c10/util/Exception.h>

namespace seqmatchnet {

std::string first_error_line(const std::exception& e, size_t max_chars) {
  const auto* c10 = dynamic_cast<const c10::Error*>(&e);
  const std::string what = c10 ? c10->what_without_backtrace() : e.what();
  std::string line = what.substr(0, what.find('\n'));
  if (line.size() > max_chars) line = line.substr(0, max_chars > 3 ? max_chars - 3 : 0) + "...";
  return line;
}

}  // namespace seqmatchnet
