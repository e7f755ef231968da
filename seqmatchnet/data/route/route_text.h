#pragma once
// The small text parsers the track readers share (gps_track.h): trimming, splitting a CSV line,
// numbers that must be whole, and ISO 8601 times, without throwing, so that each reader words
// its own error with its file and line.

#include <string>
#include <vector>

namespace seqmatchnet {

// `text` without leading and trailing spaces, tabs, CR and LF.
std::string trimmed(const std::string& text);

// `line` split at every `separator`, each field trimmed. "a, b,,c" -> {"a", "b", "", "c"}.
std::vector<std::string> split_fields(const std::string& line, char separator);

// Parses the whole of `text` (already trimmed) as a finite decimal number ("12", "-3.5", "1e3")
// into *value. False for "", "abc", "12abc", "nan", "inf" or a value beyond the double range.
bool parse_number(const std::string& text, double* value);

// Parses the whole of `text` as an ISO 8601 date and time (the forms parse_iso8601 in
// gps_track.h lists) into *seconds since the Unix epoch, UTC. False when it is not one or a
// field is out of range.
bool parse_iso8601_seconds(const std::string& text, double* seconds);

}  // namespace seqmatchnet
