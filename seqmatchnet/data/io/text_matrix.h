#pragma once
// Numeric tables in plain text (.csv, .txt): positions or sequence bounds written by hand or by
// a spreadsheet.
//
// Format: one row per line, numbers separated by commas and/or whitespace ("1.5, 2", "1.5 2",
// "1.5,2"). Blank lines and lines whose first non-blank character is '#' are ignored. If the
// first remaining line is not all numbers it is a header ("x,y", "easting northing") and is
// skipped. Line endings may be \n or \r\n; a UTF-8 byte order mark is ignored.

#include <string>

#include "seqmatchnet/common/matrix.h"

namespace seqmatchnet {

// Reads the table as an [N, C] float64 matrix, N >= 1 and C >= 1. Throws UserError, naming the
// file and (where there is one) the 1-based line:
//   "pos.csv: file not found"
//   "pos.csv: no numbers found (expected rows of numbers separated by commas or spaces)"
//   "pos.csv:7: expected 2 numbers like line 1, found 3"
//   "pos.csv:4: 'abc' is not a number (column 2)"
//   "pos.csv:4: empty cell (column 3)"
//   "pos.csv:5: 'nan' in column 1, expected a finite number"
Matrix<double> read_text_matrix(const std::string& path);

}  // namespace seqmatchnet
