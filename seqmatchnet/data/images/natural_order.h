#pragma once
// File names in the order a person numbers frames: runs of digits compare as numbers, so
// frame2.png comes before frame10.png (plain byte order would put frame10 first). Everything
// else compares byte by byte; equal numbers with more leading zeros ("frame007" vs "frame7")
// come after fewer, so the order is total and the same on every machine.

#include <string>

namespace seqmatchnet {

// a before b in natural order.
bool natural_less(const std::string& a, const std::string& b);

}  // namespace seqmatchnet
