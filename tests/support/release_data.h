#pragma once
// Where the tests find the authors' released struct files (../shared beside the checkout), and
// how they skip when a fresh clone has none. Needs SEQMATCHNET_SOURCE_DIR (both test binaries
// define it).

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <random>
#include <string>

#include "seqmatchnet/data/io/npy.h"

namespace seqmatchnet {
namespace test {

// The release root: holds structFiles/ (descData/ is not shipped with the shared data).
inline std::string release_root() { return std::string(SEQMATCHNET_SOURCE_DIR) + "/../shared/data/seqnet-release"; }
inline std::string release_struct(const std::string& name) { return release_root() + "/structFiles/" + name; }
inline bool have_release() { return std::filesystem::is_directory(release_root() + "/structFiles"); }

// Writes `path`: `rows` random 8-D float32 descriptors (seeded by `rows`), standing in for one of
// the release's NetVLAD files, which ../shared does not ship.
inline void write_random_descriptors(const std::string& path, int64_t rows) {
  std::mt19937 rng(static_cast<unsigned>(rows));
  std::normal_distribution<float> normal;
  Matrix<float> m(rows, 8);
  for (float& v : m.values) v = normal(rng);
  write_npy(path, m);
}

}  // namespace test
}  // namespace seqmatchnet

// Skips the current test when the struct files are absent.
#define SKIP_WITHOUT_RELEASE()                                                                           \
  if (!::seqmatchnet::test::have_release())                                                              \
  GTEST_SKIP() << "the authors' release struct files are not beside the checkout ("                      \
               << ::seqmatchnet::test::release_root() << "/structFiles)"
