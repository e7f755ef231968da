#pragma once
// Names of a map's or a query's frames: a text file of one name per line, in row order (what
// `describe` writes beside its descriptors as <out>_names.txt, and a map keeps as names.txt).

#include <cstdint>
#include <string>
#include <vector>

namespace seqmatchnet {

// The `frames` names of `file` (a trailing carriage return dropped from each line), or "0", "1",
// ... when `file` is empty. UserError: "q_names.txt: cannot read", "q_names.txt has 12 lines,
// expected one per frame of q.npy (13)" (`of` names what the frames are).
std::vector<std::string> read_frame_names(const std::string& file, int64_t frames, const std::string& of);

}  // namespace seqmatchnet
