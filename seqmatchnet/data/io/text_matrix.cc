#include "seqmatchnet/data/io/text_matrix.h"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {
namespace {

constexpr size_t kMaxTokenEcho = 40;  // how much of a bad cell an error message quotes

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw UserError(where + ": " + what);
}

std::string read_whole_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) fail(path, "file not found");
  if (fs::is_directory(status)) fail(path, "is a folder, expected a text file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, std::string("cannot open for reading (") + std::strerror(errno) + ")");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(path, "read failed");
  return text.str();
}

bool is_space(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }

struct Cells {
  std::vector<std::string> tokens;
  int empty_cell = 0;  // 1-based column of the first empty comma-separated cell; 0 if none
};

// Commas and whitespace both separate numbers, but two commas with nothing between them (or a
// trailing comma) mean a missing value, which must not silently shift the columns.
Cells split_cells(const std::string& line) {
  Cells cells;
  bool saw_comma = false;
  bool field_has_token = false;
  auto note_empty = [&] {
    if (!field_has_token && cells.empty_cell == 0) cells.empty_cell = static_cast<int>(cells.tokens.size()) + 1;
  };
  size_t i = 0;
  while (i < line.size()) {
    if (line[i] == ',') {
      note_empty();
      saw_comma = true;
      field_has_token = false;
      ++i;
    } else if (is_space(line[i])) {
      ++i;
    } else {
      size_t j = i;
      while (j < line.size() && line[j] != ',' && !is_space(line[j])) ++j;
      cells.tokens.push_back(line.substr(i, j - i));
      field_has_token = true;
      i = j;
    }
  }
  if (saw_comma) note_empty();
  return cells;
}

enum class Parsed { kNumber, kNotNumber, kOutOfRange };

// std::from_chars, unlike strtod, ignores the locale: "1.5" means 1.5 everywhere.
Parsed parse_number(const std::string& token, double& value) {
  const char* first = token.data();
  const char* last = token.data() + token.size();
  const bool plus = first != last && *first == '+';  // from_chars takes '-' but not '+'
  if (plus) ++first;
  if (first == last || (plus && *first == '-')) return Parsed::kNotNumber;
  const auto [end, ec] = std::from_chars(first, last, value);
  if (end != last) return Parsed::kNotNumber;
  if (ec == std::errc::result_out_of_range) return Parsed::kOutOfRange;
  if (ec != std::errc()) return Parsed::kNotNumber;
  return Parsed::kNumber;
}

std::string echo(const std::string& token) {
  return token.size() <= kMaxTokenEcho ? token : token.substr(0, kMaxTokenEcho) + "...";
}

struct Table {
  std::vector<double> values;
  int64_t cols = 0;
  int64_t first_data_line = 0;
  bool seen_content = false;  // a header may only be the first non-comment line
};

void add_line(const std::string& path, int64_t line_number, const std::string& line, Table& table) {
  size_t start = 0;
  while (start < line.size() && is_space(line[start])) ++start;
  if (start == line.size() || line[start] == '#') return;
  const bool may_be_header = !table.seen_content;
  table.seen_content = true;
  const std::string where = path + ":" + std::to_string(line_number);

  const Cells cells = split_cells(line);
  std::vector<double> numbers(cells.tokens.size());
  std::vector<Parsed> parsed(cells.tokens.size());
  for (size_t k = 0; k < cells.tokens.size(); ++k) parsed[k] = parse_number(cells.tokens[k], numbers[k]);
  for (size_t k = 0; k < cells.tokens.size(); ++k) {
    if (parsed[k] != Parsed::kNotNumber) continue;
    if (may_be_header) return;
    fail(where, "'" + echo(cells.tokens[k]) + "' is not a number (column " + std::to_string(k + 1) + ")");
  }
  if (cells.empty_cell) fail(where, "empty cell (column " + std::to_string(cells.empty_cell) + ")");
  for (size_t k = 0; k < numbers.size(); ++k) {
    if (parsed[k] == Parsed::kOutOfRange || !std::isfinite(numbers[k])) {
      fail(where, "'" + echo(cells.tokens[k]) + "' in column " + std::to_string(k + 1) + ", expected a finite number");
    }
  }
  const auto count = static_cast<int64_t>(numbers.size());
  if (table.first_data_line == 0) {
    table.first_data_line = line_number;
    table.cols = count;
  } else if (count != table.cols) {
    fail(where, "expected " + std::to_string(table.cols) + " numbers like line " +
                    std::to_string(table.first_data_line) + ", found " + std::to_string(count));
  }
  table.values.insert(table.values.end(), numbers.begin(), numbers.end());
}

}  // namespace

Matrix<double> read_text_matrix(const std::string& path) {
  const std::string text = read_whole_file(path);
  Table table;
  size_t start = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  for (int64_t line_number = 1; start < text.size(); ++line_number) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    add_line(path, line_number, line, table);
    start = end + 1;
  }
  if (table.values.empty()) fail(path, "no numbers found (expected rows of numbers separated by commas or spaces)");
  Matrix<double> m;
  m.cols = table.cols;
  m.rows = static_cast<int64_t>(table.values.size()) / table.cols;
  m.values = std::move(table.values);
  return m;
}

}  // namespace seqmatchnet
