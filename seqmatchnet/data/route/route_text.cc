#include "seqmatchnet/data/route/route_text.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>

namespace seqmatchnet {

namespace {

// Days from 1970-01-01 to the proleptic Gregorian date (Howard Hinnant's days_from_civil).
int64_t days_from_civil(int64_t year, int64_t month, int64_t day) {
  year -= month <= 2;
  const int64_t era = (year >= 0 ? year : year - 399) / 400;
  const int64_t year_of_era = year - era * 400;
  const int64_t day_of_year = (153 * (month + (month > 2 ? -3 : 9)) + 2) / 5 + day - 1;
  const int64_t day_of_era = year_of_era * 365 + year_of_era / 4 - year_of_era / 100 + day_of_year;
  return era * 146097 + day_of_era - 719468;
}

int days_in_month(int year, int month) {
  static const int days[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  return month == 2 && leap ? 29 : days[month - 1];
}

// A cursor over the text being parsed: exactly `count` digits, or one expected character.
class Cursor {
 public:
  explicit Cursor(const std::string& text) : text_(text) {}
  bool digits(size_t count, int* value) {
    if (at_ + count > text_.size()) return false;
    int v = 0;
    for (size_t i = 0; i < count; ++i) {
      const char c = text_[at_ + i];
      if (!std::isdigit(static_cast<unsigned char>(c))) return false;
      v = v * 10 + (c - '0');
    }
    at_ += count;
    *value = v;
    return true;
  }
  bool literal(char c) {
    if (at_ < text_.size() && text_[at_] == c) {
      ++at_;
      return true;
    }
    return false;
  }
  // A fraction after the '.' or ',' of the seconds: ".25" -> 0.25 (at least one digit).
  bool fraction(double* value) {
    double scale = 0.1, v = 0;
    size_t n = 0;
    while (at_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[at_]))) {
      v += (text_[at_++] - '0') * scale;
      scale /= 10;
      ++n;
    }
    *value = v;
    return n > 0;
  }
  bool done() const { return at_ == text_.size(); }

 private:
  const std::string& text_;
  size_t at_ = 0;
};

}  // namespace

std::string trimmed(const std::string& text) {
  const char* space = " \t\r\n";
  const size_t first = text.find_first_not_of(space);
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(space) - first + 1);
}

std::vector<std::string> split_fields(const std::string& line, char separator) {
  std::vector<std::string> fields;
  size_t start = 0;
  while (true) {
    const size_t end = line.find(separator, start);
    fields.push_back(trimmed(line.substr(start, end == std::string::npos ? std::string::npos : end - start)));
    if (end == std::string::npos) return fields;
    start = end + 1;
  }
}

bool parse_number(const std::string& text, double* value) {
  if (text.empty()) return false;
  // strtod also reads "nan", "inf" and hex floats; a position is none of those.
  for (const char c : text) {
    if (!std::isdigit(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '+' && c != 'e' && c != 'E') {
      return false;
    }
  }
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

bool parse_iso8601_seconds(const std::string& text, double* seconds) {
  Cursor c(text);
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, second = 0;
  if (!(c.digits(4, &year) && c.literal('-') && c.digits(2, &month) && c.literal('-') && c.digits(2, &day))) return false;
  if (!(c.literal('T') || c.literal('t') || c.literal(' '))) return false;
  if (!(c.digits(2, &hour) && c.literal(':') && c.digits(2, &minute) && c.literal(':') && c.digits(2, &second))) return false;
  double fraction = 0;
  if ((c.literal('.') || c.literal(',')) && !c.fraction(&fraction)) return false;
  int offset_minutes = 0;  // local time minus UTC
  if (c.literal('Z') || c.literal('z')) {
  } else if (!c.done()) {
    int sign = 0;
    if (c.literal('+')) sign = 1;
    else if (c.literal('-')) sign = -1;
    else return false;
    int offset_hours = 0, offset_mins = 0;
    if (!c.digits(2, &offset_hours)) return false;
    if (!c.done()) {
      c.literal(':');
      if (!c.digits(2, &offset_mins)) return false;
    }
    if (offset_hours > 23 || offset_mins > 59) return false;
    offset_minutes = sign * (offset_hours * 60 + offset_mins);
  }
  if (!c.done()) return false;
  if (month < 1 || month > 12 || day < 1 || day > days_in_month(year, month)) return false;
  if (hour > 23 || minute > 59 || second > 60) return false;
  const int64_t whole = days_from_civil(year, month, day) * 86400 + hour * 3600 + minute * 60 + second -
                        static_cast<int64_t>(offset_minutes) * 60;
  *seconds = static_cast<double>(whole) + fraction;
  return true;
}

}  // namespace seqmatchnet
