#pragma once
// How the file readers write shapes and numbers into their error messages.

#include <cstddef>
#include <sstream>
#include <string>
#include <vector>

namespace seqmatchnet {

// A shape as "[2, 3]" ("[]" for a scalar), for any integer type of dimension.
template <typename Int>
std::string shape_text(const std::vector<Int>& shape) {
  std::string text = "[";
  for (size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
  return text + "]";
}

// A value with up to 10 significant digits, as std::ostream writes it: "0.5", "1e+300".
inline std::string number_text(double v) {
  std::ostringstream out;
  out.precision(10);
  out << v;
  return out.str();
}

}  // namespace seqmatchnet
