#pragma once
// Checks the zip container of a LibTorch file (checkpoint or TorchScript export) before
// LibTorch parses it.
//
// Why: LibTorch's reader checks none of the zip's CRC-32s, and its parsers trust what they
// read: a flipped byte in the pickled object graph or the TorchScript source can send the
// type parser into endless recursion (a crash, not an exception). So the directory is checked
// for consistency (every entry inside the file, local headers agreeing with the central
// directory) and every stored entry against its CRC-32 first; only then does LibTorch see it.
// Entries holding tensor bytes ("<archive>/data/<n>") are left to the caller's per-tensor
// checksums, which can name the tensor; everything else must pass here.

#include <cstdint>
#include <string>
#include <vector>

namespace seqmatchnet {

struct ZipScan {
  std::string problem;                      // why the container is unusable; "" when it is sound
  std::vector<std::string> crc_mismatches;  // entries whose stored bytes fail their CRC-32
  int64_t entries = 0;                      // entries in the central directory
};

// Reads `path`'s zip directory and every stored entry (zip64 included). Never throws for bad
// content: `problem` says what is wrong ("no zip end-of-central-directory record: truncated,
// or not a zip file").
ZipScan scan_zip(const std::string& path);

// Whether `entry` holds a tensor's bytes in a LibTorch archive: "<archive>/data/<digits>".
bool is_tensor_data_entry(const std::string& entry);

// scan_zip, as one-line UserErrors naming `path`:
//   "<path>: not <what>, or damaged (<problem>)"          when the container is unusable;
//   "<path>: damaged: <entry> fails its CRC-32 check"     when an entry other than tensor data does.
// Returns the tensor-data entries that fail their CRC-32 (for the caller to name or refuse).
std::vector<std::string> require_sound_zip(const std::string& path, const std::string& what);

}  // namespace seqmatchnet
