#include "seqmatchnet/data/images/natural_order.h"

#include <cctype>

namespace seqmatchnet {

namespace {

bool is_digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

}  // namespace

bool natural_less(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  int zeros_tie = 0;  // <0: a had fewer leading zeros in the first tied number, >0: more
  while (i < a.size() && j < b.size()) {
    if (is_digit(a[i]) && is_digit(b[j])) {
      size_t zi = i, zj = j;
      while (zi < a.size() && a[zi] == '0') ++zi;
      while (zj < b.size() && b[zj] == '0') ++zj;
      size_t ei = zi, ej = zj;
      while (ei < a.size() && is_digit(a[ei])) ++ei;
      while (ej < b.size() && is_digit(b[ej])) ++ej;
      // Without leading zeros, the longer run is the larger number; equal lengths compare digit by digit.
      if (ei - zi != ej - zj) return ei - zi < ej - zj;
      const int digits = a.compare(zi, ei - zi, b, zj, ej - zj);
      if (digits != 0) return digits < 0;
      if (zeros_tie == 0 && (zi - i) != (zj - j)) zeros_tie = (zi - i) < (zj - j) ? -1 : 1;
      i = ei;
      j = ej;
      continue;
    }
    if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
    ++i;
    ++j;
  }
  if ((a.size() - i) != (b.size() - j)) return a.size() - i < b.size() - j;
  return zeros_tie < 0;
}

}  // namespace seqmatchnet
