#include "seqmatchnet/data/io/npy.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <new>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/io/format_text.h"

// Elements are decoded with memcpy into native integers and floats, which is only right on a
// little-endian host; every platform LibTorch ships for is one.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "npy.cc assumes a little-endian host");

namespace seqmatchnet {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;
constexpr size_t kMaxHeaderEcho = 160;  // how much of a damaged header an error message quotes

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw UserError(path + ": " + what);
}

// ---- Header ---------------------------------------------------------------------------------

struct Header {
  std::string descr;  // as written, e.g. "<f4"
  char kind = 0;      // 'f', 'i' or 'u'; 0 for anything this reader cannot decode
  int itemsize = 0;
  bool fortran_order = false;
  std::vector<int64_t> shape;
  int64_t data_offset = 0;

  int rank() const { return static_cast<int>(shape.size()); }
  int64_t rows() const { return shape.empty() ? 1 : shape[0]; }
  int64_t cols() const { return shape.size() == 2 ? shape[1] : 1; }
  std::string dtype_name() const {
    const char* base = kind == 'f' ? "float" : kind == 'i' ? "int" : "uint";
    return base + std::to_string(8 * itemsize);
  }
};

// One value of the header dictionary. The header is a Python literal such as
//   {'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }
// so only strings, True/False and tuples of integers need to be understood; lists and dicts
// (structured dtypes) are skipped and reported as such.
struct HeaderValue {
  enum Kind { kString, kBool, kTuple, kOther } kind = kOther;
  std::string text;
  bool flag = false;
  std::vector<int64_t> ints;
};

class HeaderParser {
 public:
  HeaderParser(const std::string& path, const std::string& text) : path_(path), text_(text) {}

  std::map<std::string, HeaderValue> parse_dict() {
    expect('{');
    std::map<std::string, HeaderValue> dict;
    while (true) {
      skip_space();
      if (peek() == '}') break;
      const std::string key = parse_string();
      expect(':');
      dict[key] = parse_value();
      skip_space();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (peek() != '}') damaged("expected ',' or '}' after the value of '" + key + "'");
    }
    return dict;
  }

 private:
  [[noreturn]] void damaged(const std::string& why) const {
    std::string echo = text_.substr(0, kMaxHeaderEcho);
    while (!echo.empty() && (echo.back() == '\n' || echo.back() == ' ')) echo.pop_back();
    std::replace(echo.begin(), echo.end(), '\n', ' ');
    fail(path_, "damaged .npy header (" + why + "): " + echo);
  }
  char peek() const { return pos_ < text_.size() ? text_[pos_] : '\0'; }
  void skip_space() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  void expect(char c) {
    skip_space();
    if (peek() != c) damaged(std::string("expected '") + c + "'");
    ++pos_;
  }
  std::string parse_string() {
    skip_space();
    const char quote = peek();
    if (quote != '\'' && quote != '"') damaged("expected a quoted key or value");
    const size_t end = text_.find(quote, pos_ + 1);
    if (end == std::string::npos) damaged("unterminated string");
    std::string s = text_.substr(pos_ + 1, end - pos_ - 1);
    pos_ = end + 1;
    return s;
  }
  bool parse_word(const char* word) {
    const size_t n = std::strlen(word);
    if (text_.compare(pos_, n, word) != 0) return false;
    pos_ += n;
    return true;
  }
  int64_t parse_int() {
    skip_space();
    if (!std::isdigit(static_cast<unsigned char>(peek()))) damaged("expected a non-negative integer in the shape");
    int64_t value = 0;
    while (std::isdigit(static_cast<unsigned char>(peek()))) {
      const int digit = text_[pos_++] - '0';
      if (value > (std::numeric_limits<int64_t>::max() - digit) / 10) damaged("shape value too large");
      value = value * 10 + digit;
    }
    if (peek() == 'L') ++pos_;  // Python 2 longs, as old NumPy wrote them
    return value;
  }
  std::vector<int64_t> parse_tuple() {
    expect('(');
    std::vector<int64_t> ints;
    while (true) {
      skip_space();
      if (peek() == ')') break;
      ints.push_back(parse_int());
      skip_space();
      if (peek() == ',') {
        ++pos_;
      } else if (peek() != ')') {
        damaged("expected ',' or ')' in the shape");
      }
    }
    ++pos_;
    return ints;
  }
  void skip_bracketed() {
    int depth = 0;
    do {
      const char c = peek();
      if (c == '\0') damaged("unbalanced brackets");
      if (c == '\'' || c == '"') {
        parse_string();
        continue;
      }
      if (c == '[' || c == '(' || c == '{') ++depth;
      if (c == ']' || c == ')' || c == '}') --depth;
      ++pos_;
    } while (depth > 0);
  }
  HeaderValue parse_value() {
    skip_space();
    HeaderValue v;
    const char c = peek();
    if (c == '\'' || c == '"') {
      v.kind = HeaderValue::kString;
      v.text = parse_string();
    } else if (parse_word("True")) {
      v.kind = HeaderValue::kBool;
      v.flag = true;
    } else if (parse_word("False")) {
      v.kind = HeaderValue::kBool;
    } else if (c == '(') {
      v.kind = HeaderValue::kTuple;
      v.ints = parse_tuple();
    } else if (c == '[' || c == '{') {
      skip_bracketed();
    } else {
      damaged("unexpected value");
    }
    return v;
  }

  const std::string& path_;
  const std::string& text_;
  size_t pos_ = 0;
};

// Fills kind/itemsize from descr. Only big-endian data is an error here: whether a dtype is
// acceptable depends on the reader, which says what it expected.
void parse_descr(const std::string& path, Header& h) {
  const std::string& d = h.descr;
  if (d.size() < 3 || d.size() > 4) return;
  const std::string digits = d.substr(2);
  if (!std::all_of(digits.begin(), digits.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
    return;
  }
  const int size = std::stoi(digits);
  const char order = d[0];
  if (order == '>' && size > 1) {
    fail(path, "big-endian dtype '" + d + "' is not supported (save it with a.astype('<" + d.substr(1) + "'))");
  }
  if (order != '<' && order != '|' && order != '=' && order != '>') return;
  const char kind = d[1];
  const bool float_ok = kind == 'f' && (size == 2 || size == 4 || size == 8);
  const bool int_ok = (kind == 'i' || kind == 'u') && (size == 1 || size == 2 || size == 4 || size == 8);
  if (float_ok || int_ok) {
    h.kind = kind;
    h.itemsize = size;
  }
}

Header header_from_dict(const std::string& path, const std::string& text) {
  const auto dict = HeaderParser(path, text).parse_dict();
  auto find = [&](const char* key, HeaderValue::Kind kind, const char* what) -> const HeaderValue& {
    const auto it = dict.find(key);
    if (it == dict.end()) fail(path, std::string("damaged .npy header: no '") + key + "' entry");
    if (it->second.kind == kind) return it->second;
    if (std::string(key) == "descr") {
      fail(path, "expected a plain numeric array, found a structured dtype (record array)");
    }
    fail(path, std::string("damaged .npy header: '") + key + "' is not " + what);
  };
  Header h;
  h.descr = find("descr", HeaderValue::kString, "a string").text;
  h.fortran_order = find("fortran_order", HeaderValue::kBool, "True or False").flag;
  h.shape = find("shape", HeaderValue::kTuple, "a tuple").ints;
  parse_descr(path, h);
  return h;
}

// ---- Opening --------------------------------------------------------------------------------

struct NpyFile {
  std::ifstream in;
  Header header;
  int64_t file_size = 0;
};

uint32_t little_endian(const unsigned char* p, int bytes) {
  uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

void open_stream(const std::string& path, NpyFile& f) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) fail(path, "file not found");
  if (fs::is_directory(status)) fail(path, "is a folder, expected a .npy file");
  f.in.open(path, std::ios::binary);
  if (!f.in) fail(path, std::string("cannot open for reading (") + std::strerror(errno) + ")");
  f.file_size = static_cast<int64_t>(fs::file_size(path, ec));
  if (ec) fail(path, "cannot read the file size (" + ec.message() + ")");
}

// Reads magic, version and header; leaves the stream at the first data byte.
void read_preamble(const std::string& path, NpyFile& f) {
  unsigned char pre[12] = {};
  f.in.read(reinterpret_cast<char*>(pre), 10);
  const auto got = static_cast<size_t>(f.in.gcount());
  if (got < kMagicSize || std::memcmp(pre, kMagic, kMagicSize) != 0) {
    if (got >= 4 && std::memcmp(pre, "PK\x03\x04", 4) == 0) {
      fail(path, "is a zip archive (.npz?), expected a single .npy array");
    }
    fail(path, "not a NumPy .npy file (expected the magic bytes \\x93NUMPY at the start)");
  }
  if (got < 10) fail(path, "truncated: file ends inside the .npy preamble (" + std::to_string(got) + " bytes)");
  const int major = pre[6];
  if (major < 1 || major > 3) {
    fail(path, "unsupported .npy format version " + std::to_string(major) + "." + std::to_string(pre[7]) +
                   " (expected 1.0, 2.0 or 3.0)");
  }
  const int length_bytes = major == 1 ? 2 : 4;
  if (length_bytes == 4) f.in.read(reinterpret_cast<char*>(pre + 10), 2);
  const int64_t preamble = 8 + length_bytes;
  const int64_t header_length = little_endian(pre + 8, length_bytes);
  if (!f.in || preamble + header_length > f.file_size) {
    fail(path, "truncated: the .npy header is " + std::to_string(header_length) + " bytes, file has " +
                   std::to_string(f.file_size) + " bytes");
  }
  std::string text(static_cast<size_t>(header_length), '\0');
  f.in.read(text.data(), header_length);
  if (!f.in) fail(path, "cannot read the .npy header");
  f.header = header_from_dict(path, text);
  f.header.data_offset = preamble + header_length;
}

NpyFile open_npy(const std::string& path) {
  NpyFile f;
  open_stream(path, f);
  read_preamble(path, f);
  return f;
}

// Rank 1 or 2, and as many data bytes as the shape needs.
void check_layout(const std::string& path, const NpyFile& f) {
  const Header& h = f.header;
  if (h.rank() < 1 || h.rank() > 2) {
    fail(path, "expected a 1-D or 2-D array, found " + std::to_string(h.rank()) + "-D " + shape_text(h.shape));
  }
  const int64_t available = f.file_size - h.data_offset;
  const int64_t limit = std::numeric_limits<int64_t>::max() / h.itemsize;
  int64_t count = 1;
  bool overflow = false;
  for (int64_t n : h.shape) {
    if (n != 0 && count > limit / n) overflow = true;
    count = overflow ? count : count * n;
  }
  if (overflow || count * h.itemsize > available) {
    const std::string need = overflow ? "more than 2^63" : std::to_string(count * h.itemsize);
    fail(path, "truncated: header says " + shape_text(h.shape) + " " + h.dtype_name() + " (" + need +
                   " bytes of data), file has " + std::to_string(available) + " bytes of data after its " +
                   std::to_string(h.data_offset) + "-byte header");
  }
}

void require_kind(const std::string& path, const Header& h, const std::string& kinds, const std::string& expected) {
  if (h.kind == 0 || kinds.find(h.kind) == std::string::npos) {
    fail(path, "expected " + expected + ", found dtype '" + h.descr + "'");
  }
}

// ---- Element decoding -----------------------------------------------------------------------

float half_to_float(uint16_t bits) {
  const bool negative = bits & 0x8000;
  const int exponent = (bits >> 10) & 0x1f;
  const int mantissa = bits & 0x3ff;
  float magnitude;
  if (exponent == 0) {
    magnitude = std::ldexp(static_cast<float>(mantissa), -24);  // zero or subnormal
  } else if (exponent == 31) {
    magnitude = mantissa ? std::numeric_limits<float>::quiet_NaN() : std::numeric_limits<float>::infinity();
  } else {
    magnitude = std::ldexp(static_cast<float>(mantissa | 0x400), exponent - 25);
  }
  return negative ? -magnitude : magnitude;
}

template <typename T>
T load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

double decode_float(const unsigned char* p, int size) {
  if (size == 2) return half_to_float(load<uint16_t>(p));
  if (size == 4) return load<float>(p);
  return load<double>(p);
}

int64_t decode_signed(const unsigned char* p, int size) {
  if (size == 1) return load<int8_t>(p);
  if (size == 2) return load<int16_t>(p);
  if (size == 4) return load<int32_t>(p);
  return load<int64_t>(p);
}

uint64_t decode_unsigned(const unsigned char* p, int size) {
  if (size == 1) return load<uint8_t>(p);
  if (size == 2) return load<uint16_t>(p);
  if (size == 4) return load<uint32_t>(p);
  return load<uint64_t>(p);
}

std::string element_name(const Header& h, int64_t r, int64_t c) {
  if (h.rank() == 1) return "element " + std::to_string(r);
  return "element (" + std::to_string(r) + ", " + std::to_string(c) + ")";
}

// Whether the file stores exactly T's bytes: then no element needs converting.
template <typename T>
bool stored_as(const Header& h) {
  if (h.itemsize != static_cast<int>(sizeof(T))) return false;
  if constexpr (std::is_floating_point_v<T>) return h.kind == 'f';
  return h.kind == (std::is_signed_v<T> ? 'i' : 'u');
}

void read_bytes(const std::string& path, NpyFile& f, void* into, int64_t bytes) {
  // libstdc++ passes a read larger than its buffer straight to read(2) into `into`.
  f.in.read(static_cast<char*>(into), static_cast<std::streamsize>(bytes));
  if (!f.in) fail(path, "read failed inside the data (file changed while reading?)");
}

// Fills out[0, rows * cols) row-major. The same layout as in memory is one read into `out`;
// anything else is streamed in chunks, so that converting (say) float16 to float32 needs no
// second full-size buffer. convert(bytes, r, c) returns the value of element (r, c).
template <typename T, typename Convert>
void read_data(const std::string& path, NpyFile& f, T* out, Convert convert) {
  const Header& h = f.header;
  const int64_t rows = h.rows();
  const int64_t cols = h.cols();
  const int64_t count = rows * cols;
  // Fortran order of a single row or column is C order too.
  const bool c_layout = !h.fortran_order || rows <= 1 || cols <= 1;
  if (stored_as<T>(h) && c_layout) {
    if (count > 0) read_bytes(path, f, out, count * h.itemsize);
    return;
  }
  const int64_t per_chunk = std::max<int64_t>(1, (int64_t{1} << 20) / h.itemsize);
  std::vector<unsigned char> buffer(static_cast<size_t>(std::min(per_chunk, std::max<int64_t>(count, 1)) * h.itemsize));
  // (r, c) of the next element in file order, stepped rather than divided out of its index.
  int64_t r = 0, c = 0;
  for (int64_t first = 0; first < count; first += per_chunk) {
    const int64_t n = std::min(per_chunk, count - first);
    read_bytes(path, f, buffer.data(), n * h.itemsize);
    for (int64_t k = 0; k < n; ++k) {
      out[r * cols + c] = convert(buffer.data() + k * h.itemsize, r, c);
      if (h.fortran_order && ++r == rows) {
        r = 0;
        ++c;
      } else if (!h.fortran_order && ++c == cols) {
        c = 0;
        ++r;
      }
    }
  }
}

// Opens, checks dtype and layout, asks `destination` for memory, reads; turns an out-of-memory on
// an absurd but file-backed shape into a UserError.
template <typename T, typename MakeConvert>
void read_npy(const std::string& path, int* file_rank, const std::string& kinds, const std::string& expected,
              MakeConvert make_convert, const Destination<T>& destination) {
  NpyFile f = open_npy(path);
  require_kind(path, f.header, kinds, expected);
  check_layout(path, f);
  if (file_rank) *file_rank = f.header.rank();
  T* out = nullptr;
  try {
    out = destination(f.header.rows(), f.header.cols());
  } catch (const std::bad_alloc&) {
    fail(path, "not enough memory to load " + shape_text(f.header.shape) + " " + f.header.dtype_name());
  } catch (const std::length_error&) {
    fail(path, "not enough memory to load " + shape_text(f.header.shape) + " " + f.header.dtype_name());
  }
  read_data<T>(path, f, out, make_convert(f.header));
}

// read_npy into a new Matrix.
template <typename T, typename MakeConvert>
Matrix<T> read_npy_matrix(const std::string& path, int* file_rank, const std::string& kinds, const std::string& expected,
                          MakeConvert make_convert) {
  Matrix<T> m;
  read_npy<T>(path, file_rank, kinds, expected, make_convert, [&m](int64_t rows, int64_t cols) {
    m = Matrix<T>(rows, cols);
    return m.values.data();
  });
  return m;
}

// ---- Writing --------------------------------------------------------------------------------

// Header padded with spaces so that the data starts on a 64-byte boundary, as NumPy does.
std::string padded_header(const std::string& dict, size_t preamble) {
  const size_t unpadded = preamble + dict.size() + 1;
  return dict + std::string((64 - unpadded % 64) % 64, ' ') + "\n";
}

// Writes one C-order array: `shape` as NumPy prints its tuple ("3, 4" or "5,"), `bytes` of data.
void write_npy_bytes(const std::string& path, const char* descr, const std::string& shape, const void* data,
                     size_t bytes) {
  const std::string dict =
      std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': (" + shape + "), }";
  int major = 1;
  std::string header = padded_header(dict, 10);
  if (header.size() > 0xffff) {
    major = 2;
    header = padded_header(dict, 12);
  }
  // write_stream_atomically reports a failed write (a full disk) with the system's reason.
  write_stream_atomically(path, [&](std::ostream& out) {
    out.write(kMagic, kMagicSize);
    out.put(static_cast<char>(major));
    out.put(0);
    const uint32_t length = static_cast<uint32_t>(header.size());
    for (int i = 0; i < (major == 1 ? 2 : 4); ++i) out.put(static_cast<char>((length >> (8 * i)) & 0xff));
    out << header;
    // One write: libstdc++ hands a block larger than its buffer to the kernel as it is.
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
  });
}

template <typename T>
void write_npy_as(const std::string& path, MatrixView<T> m, const char* descr) {
  write_npy_bytes(path, descr, std::to_string(m.rows) + ", " + std::to_string(m.cols), m.values, m.size() * sizeof(T));
}

const char kFloat32Kinds[] = "f";
const char kFloat32Expected[] = "a float16/float32/float64 array";

auto float32_converter(const std::string& path) {
  return [&path](const Header& h) {
    return [&path, &h](const unsigned char* p, int64_t r, int64_t c) {
      const double v = decode_float(p, h.itemsize);
      const float narrowed = static_cast<float>(v);
      if (std::isinf(narrowed) && std::isfinite(v)) {
        fail(path, element_name(h, r, c) + " is " + number_text(v) + ", outside the float32 range");
      }
      return narrowed;
    };
  };
}

}  // namespace

Matrix<float> read_npy_float32(const std::string& path, int* file_rank) {
  return read_npy_matrix<float>(path, file_rank, kFloat32Kinds, kFloat32Expected, float32_converter(path));
}

void read_npy_float32_into(const std::string& path, const Destination<float>& destination, int* file_rank) {
  read_npy<float>(path, file_rank, kFloat32Kinds, kFloat32Expected, float32_converter(path), destination);
}

Matrix<double> read_npy_float64(const std::string& path, int* file_rank) {
  return read_npy_matrix<double>(path, file_rank, "fiu", "a float or integer array", [](const Header& h) {
    return [&h](const unsigned char* p, int64_t, int64_t) {
      if (h.kind == 'f') return decode_float(p, h.itemsize);
      if (h.kind == 'i') return static_cast<double>(decode_signed(p, h.itemsize));
      return static_cast<double>(decode_unsigned(p, h.itemsize));
    };
  });
}

Matrix<int64_t> read_npy_int64(const std::string& path, int* file_rank) {
  const std::string expected = "an integer array (or floats with integral values)";
  return read_npy_matrix<int64_t>(path, file_rank, "fiu", expected, [&](const Header& h) {
    return [&path, &h](const unsigned char* p, int64_t r, int64_t c) -> int64_t {
      if (h.kind == 'i') return decode_signed(p, h.itemsize);
      if (h.kind == 'u') {
        const uint64_t u = decode_unsigned(p, h.itemsize);
        if (u > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
          fail(path, element_name(h, r, c) + " is " + std::to_string(u) + ", outside the int64 range");
        }
        return static_cast<int64_t>(u);
      }
      const double v = decode_float(p, h.itemsize);
      // 2^63 is exact in double; int64 holds [-2^63, 2^63).
      if (!(v == std::trunc(v) && v >= -9223372036854775808.0 && v < 9223372036854775808.0)) {
        fail(path, element_name(h, r, c) + " is " + number_text(v) + ", expected an integer");
      }
      return static_cast<int64_t>(v);
    };
  });
}

void write_npy(const std::string& path, MatrixView<float> m) { write_npy_as(path, m, "<f4"); }
void write_npy(const std::string& path, MatrixView<double> m) { write_npy_as(path, m, "<f8"); }
void write_npy(const std::string& path, MatrixView<int64_t> m) { write_npy_as(path, m, "<i8"); }

ImageStack read_npy_image_stack(const std::string& path) {
  NpyFile f = open_npy(path);
  const Header& h = f.header;
  if (h.kind != 'u' || h.itemsize != 1) {
    fail(path, "expected a uint8 image stack [N, H, W] or [N, H, W, 3], found dtype '" + h.descr + "'");
  }
  if (h.rank() != 3 && h.rank() != 4) {
    fail(path, "expected a uint8 image stack [N, H, W] or [N, H, W, 3], found " + std::to_string(h.rank()) + "-D " +
                   shape_text(h.shape));
  }
  if (h.rank() == 4 && h.shape[3] != 3 && h.shape[3] != 1) {
    fail(path, "expected 1 or 3 channels in the last axis of [N, H, W, C], found " + shape_text(h.shape));
  }
  if (h.fortran_order) fail(path, "an image stack in Fortran order is not supported (save it with np.ascontiguousarray)");
  ImageStack stack;
  stack.frames = h.shape[0];
  stack.height = h.shape[1];
  stack.width = h.shape[2];
  stack.channels = h.rank() == 4 ? h.shape[3] : 1;
  if (stack.height == 0 || stack.width == 0) fail(path, "images of size 0 in " + shape_text(h.shape));
  const int64_t bytes = stack.frames * stack.height * stack.width * stack.channels;
  const int64_t available = f.file_size - h.data_offset;
  if (bytes > available) {
    fail(path, "truncated: header says " + shape_text(h.shape) + " uint8 (" + std::to_string(bytes) +
                   " bytes of data), file has " + std::to_string(available) + " bytes of data after its " +
                   std::to_string(h.data_offset) + "-byte header");
  }
  try {
    stack.pixels.resize(static_cast<size_t>(bytes));
  } catch (const std::bad_alloc&) {
    fail(path, "not enough memory to load " + shape_text(h.shape) + " uint8");
  }
  if (bytes > 0) read_bytes(path, f, stack.pixels.data(), bytes);
  return stack;
}

void write_npy_image_stack(const std::string& path, const ImageStack& stack) {
  std::string shape = std::to_string(stack.frames) + ", " + std::to_string(stack.height) + ", " + std::to_string(stack.width);
  if (stack.channels != 1) shape += ", " + std::to_string(stack.channels);
  write_npy_bytes(path, "|u1", shape, stack.pixels.data(), stack.pixels.size());
}

}  // namespace seqmatchnet
