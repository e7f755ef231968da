#include "seqmatchnet/provenance/build_info.h"

#include "seqmatchnet/provenance/build_stamp.h"  // generated into the build folder

namespace seqmatchnet {

namespace {

std::string compiler_name() {
#if defined(__clang__)
  return "Clang " __clang_version__;
#elif defined(__GNUC__)
  return "GCC " + std::to_string(__GNUC__) + "." + std::to_string(__GNUC_MINOR__) + "." +
         std::to_string(__GNUC_PATCHLEVEL__);
#else
  return "unknown";
#endif
}

}  // namespace

const BuildInfo& build_info() {
  static const BuildInfo info{SEQMATCHNET_VERSION, SEQMATCHNET_GIT_COMMIT, SEQMATCHNET_GIT_TREE, compiler_name(),
                              SEQMATCHNET_BUILD_TYPE};
  return info;
}

std::string version_line() {
  const BuildInfo& b = build_info();
  const std::string commit = b.git_commit == "unknown" ? "unknown" : b.git_commit.substr(0, 12);
  return b.version + " (git " + commit + (b.git_tree == "dirty" ? ", dirty" : "") + ")";
}

}  // namespace seqmatchnet
