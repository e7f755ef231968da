#pragma once
// What this seqmatchnet binary is: its version (CMake's project version), the git commit it
// was built from and whether the tree had uncommitted changes, the compiler and build type.
// Stamped at build time by cmake/build_stamp.cmake.

#include <string>

namespace seqmatchnet {

struct BuildInfo {
  std::string version;     // "0.1.0"
  std::string git_commit;  // 40 hex digits, or "unknown" (not built from a git checkout)
  std::string git_tree;    // clean | dirty (tracked files differed from the commit) | unknown
  std::string compiler;    // "GCC 12.2.0"
  std::string build_type;  // Release | Debug | ...
};

const BuildInfo& build_info();

// "0.1.0 (git 1a2b3c4d5e6f, dirty)", "0.1.0 (git unknown)": one line for logs and reports.
std::string version_line();

}  // namespace seqmatchnet
