#pragma once
// What several test files share: a fresh folder per test, and checks on UserError messages.
// Header-only and without LibTorch, so that both test executables can use it.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {
namespace test {

// A base fixture that gives each test a fresh, empty folder
// <::testing::TempDir()>/<prefix><test name>_<process id>, removed again after the test. The
// process id keeps it unique when tests run in parallel (ctest runs one process per test).
// A fixture that overrides SetUp or TearDown calls these ones.
class TempFolderTest : public ::testing::Test {
 protected:
  explicit TempFolderTest(std::string prefix) : prefix_(std::move(prefix)) {}

  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::path(::testing::TempDir()) /
           (prefix_ + std::string(info->name()) + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  // The test's folder.
  const std::filesystem::path& dir() const { return dir_; }
  // The path of `name` in the test's folder.
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // Writes `text` to the file `name` in the test's folder and returns its path.
  std::string write_file(const std::string& name, const std::string& text) const {
    const std::string p = path(name);
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  // How many entries the test's folder holds (top level only).
  size_t files_in_dir() const {
    return static_cast<size_t>(
        std::distance(std::filesystem::directory_iterator(dir_), std::filesystem::directory_iterator()));
  }

 private:
  std::string prefix_;
  std::filesystem::path dir_;
};

// How many times `needle` occurs in `text` (overlapping occurrences counted).
inline size_t count_of(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// The message of the UserError that `f` throws; "" when it throws none.
template <typename F>
std::string user_error_message(F f) {
  try {
    f();
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

// The UserError message `f` throws, checked to be one line; a test failure if it throws nothing.
template <typename F>
std::string error_of(F f) {
  try {
    f();
  } catch (const UserError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << "message is not one line: " << message;
    return message;
  }
  ADD_FAILURE() << "expected a UserError";
  return "";
}

// Writes the small TorchScript image models of tests/python/make_image_model.py (cnn.pt, bn.pt,
// ...) into `dir`; false where Debian's python3-torch is missing (the caller skips, saying so).
inline bool write_python_image_models(const std::filesystem::path& dir) {
  return std::system("/usr/bin/python3 -c 'import torch' >/dev/null 2>&1") == 0 &&
         std::system(("/usr/bin/python3 " SEQMATCHNET_SOURCE_DIR "/tests/python/make_image_model.py " + dir.string())
                         .c_str()) == 0;
}

// The whole contents of a file ("" when it cannot be read).
inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The 32-bit big-endian number at byte `at` of `bytes` (PNG's IHDR width at 16, height at 20).
inline uint32_t big_endian(const std::string& bytes, size_t at) {
  uint32_t v = 0;
  for (size_t i = 0; i < 4; ++i) v = v << 8 | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

// Whether `text` contains `part`, quoting both when it does not.
inline ::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

// Writes a .npy file with the header dictionary `dict` (e.g. "{'descr': '<f4', 'fortran_order':
// False, 'shape': (3, 2), }") and the bytes `data`, laid out as numpy.save does (format 1.0):
// for dtypes and layouts our writer does not produce.
inline void write_raw_npy(const std::string& path, const std::string& dict, const std::string& data) {
  std::string header = dict + std::string((64 - (10 + dict.size() + 1) % 64) % 64, ' ') + "\n";
  std::string bytes = "\x93NUMPY\x01";
  bytes += '\0';
  bytes += static_cast<char>(header.size() & 0xff);
  bytes += static_cast<char>(header.size() >> 8);
  std::ofstream(path, std::ios::binary) << bytes << header << data;
}

// The bytes of `values` as they lie in memory.
template <typename T>
std::string raw_bytes_of(const std::vector<T>& values) {
  std::string bytes(values.size() * sizeof(T), '\0');
  std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

}  // namespace test
}  // namespace seqmatchnet
