#pragma once
// `localize`'s output, written as rows arrive: each row one line, written by one write(2) and
// so on the disk's page cache before the next frame is read; a robot can tail the file, and one
// stopped by a signal leaves every finished row and no partial one.
//
//   OUT.csv    a header line, then one row per frame; columns (LocalizedFrame, localizer.h):
//              frame, name, time, state, search, window, reference, reference_name, x, y, lat,
//              lon, distance, confidence, accepted (0/1), latency_ms, spread_xx, spread_xy,
//              spread_yy, near_best, then top1_reference, top1_distance, ... topK_distance with
//              --top-k K, and error last. A number that does not apply is empty; text with a
//              comma, quote or newline is quoted ("" for a quote inside).
//   OUT.jsonl  one JSON object per line with the same keys (null where the CSV is empty, and
//              top_references / top_distances as lists).
// Numbers are written in their shortest form that reads back to the same value (float32 for
// distances and confidences, float64 for the rest).

#include <cstdint>
#include <string>

#include "seqmatchnet/localize/localizer.h"

namespace seqmatchnet {

class RowWriter {
 public:
  // Creates (or truncates) `path`, .csv or .jsonl, and writes the CSV header. UserError naming the
  // file for another extension or a file that cannot be written.
  RowWriter(const std::string& path, int64_t top_k);
  ~RowWriter();
  RowWriter(const RowWriter&) = delete;
  RowWriter& operator=(const RowWriter&) = delete;

  // Appends `row`. UserError("<path>: cannot write: <reason>") when the write fails.
  void write(const LocalizedFrame& row);

  int64_t rows() const { return rows_; }

 private:
  void write_line(const std::string& line);

  std::string path_;
  bool jsonl_ = false;
  int64_t top_k_ = 0;
  int fd_ = -1;
  int64_t rows_ = 0;
};

// The CSV header line (no newline) and one row's line, as RowWriter writes them.
std::string csv_header(int64_t top_k);
std::string csv_line(const LocalizedFrame& row, int64_t top_k);
std::string jsonl_line(const LocalizedFrame& row);

}  // namespace seqmatchnet
