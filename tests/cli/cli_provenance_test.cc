// Every result knows where it came from, end to end through the binary: train, eval and
// figures record provenance (command line, software, machine, every input file's SHA-256 as
// sha256sum computes it); checkpoints and exports carry theirs; `info` describes each kind of
// file; and a damaged checkpoint or export is refused by every command with one line, exit 2.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "seqmatchnet/model/checkpoint.h"
#include "tests/support/cli_run.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace cli_provenance_test {

namespace fs = std::filesystem;
using nlohmann::json;

using test::RunResult;

// `sha256sum FILE`: an implementation independent of ours.
std::string sha256sum(const fs::path& file) {
  const std::string cmd = "sha256sum '" + file.string() + "'";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  char digest[65] = {};
  const size_t n = pipe ? std::fread(digest, 1, 64, pipe) : 0;
  if (pipe) ::pclose(pipe);
  return std::string(digest, n);
}

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

std::string raw_bytes(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().contiguous();
  return std::string(static_cast<const char*>(c.data_ptr()), static_cast<size_t>(c.numel()) * c.element_size());
}

// One trained run for the whole suite (training is the slow part): a simulated route written
// as files, trained for two epochs with val and test splits.
class CliProvenance : public ::testing::Test {
 protected:
  static fs::path root;  // holds route/, files.yaml, run/

  static RunResult run_in(const fs::path& dir, const std::string& args) { return test::run_seqmatchnet_in(dir, args); }
  static RunResult run(const std::string& args) { return run_in(root, args); }

  static void SetUpTestSuite() {
    root = fs::path(::testing::TempDir()) / ("seqmatchnet_cli_provenance_" + std::to_string(::getpid()));
    fs::remove_all(root);
    fs::create_directories(root);
    std::ofstream(root / "synth.yaml") << "data:\n  synthetic: {seed: 3, reference_frames: 400, dim: 16}\n";
    RunResult r = run("synth synth.yaml --out route");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::ofstream(root / "files.yaml")
        << "name: prov\n"
           "data:\n  source: files\n"
           "  reference: {descriptors: route/reference_descriptors.npy, positions: route/reference_positions.npy,"
           " seq_bounds: route/reference_seq_bounds.npy}\n"
           "  query: {descriptors: route/query_descriptors.npy, positions: route/query_positions.npy}\n"
           "  splits:\n    train: {reference: [0, 250], query: [0, 250]}\n"
           "    val: {reference: [250, 320], query: [250, 320]}\n"
           "    test: {reference: [320, 400], query: [320, 390]}\n"
           "  radius: {eval: 4, train_positive: 4, train_negative: 20}\n"
           "eval: {seq_len: 3, recall_at: [1, 5, 20]}\n"  // train's table shows R@20

           "train: {epochs: 2, seq_len: 3, optimizer: adam, lr: 0.001, weight_decay: 0}\n";
    r = run("train files.yaml --out run");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    train_log() = r.output;
  }
  static void TearDownTestSuite() {
    if (!std::getenv("SEQMATCHNET_KEEP_TEST_DIRS")) fs::remove_all(root);
  }
  static std::string& train_log() {
    static std::string log;
    return log;
  }

  // A copy of `from` with the bytes of the stored model weight flipped in the middle.
  static fs::path damaged_copy(const fs::path& from, const fs::path& to) {
    std::string bytes = test::read_file(from.string());
    const std::string needle = raw_bytes(load_checkpoint(from.string()).transform()->linear()->weight);
    const size_t at = bytes.find(needle);
    EXPECT_NE(at, std::string::npos);
    bytes[at + needle.size() / 2] ^= 0x5a;
    fs::create_directories(to.parent_path());
    std::ofstream(to, std::ios::binary) << bytes;
    return to;
  }

  static void expect_one_line_error(const RunResult& r, const std::string& needle) {
    test::expect_user_error(r, {needle});
  }
};

fs::path CliProvenance::root;

TEST_F(CliProvenance, TrainRecordsWhereEverythingCameFrom) {
  const json p = read_json(root / "run/provenance.json");
  EXPECT_EQ(read_json(root / "run/metrics.json")["provenance"], p);
  EXPECT_EQ(p["command_line"], json({SEQMATCHNET_BINARY, "train", "files.yaml", "--out", "run"}));
  EXPECT_EQ(p["software"]["seqmatchnet"]["version"], SEQMATCHNET_PROJECT_VERSION);
  const std::string commit = p["software"]["seqmatchnet"]["git_commit"];
  EXPECT_TRUE(commit == "unknown" || std::regex_match(commit, std::regex("[0-9a-f]{40}"))) << commit;
  EXPECT_EQ(p["software"]["libtorch"], "1.13.0");
  EXPECT_FALSE(p["software"]["blas"].get<std::string>().empty());
  EXPECT_FALSE(p["software"]["compiler"].get<std::string>().empty());
  EXPECT_GT(p["machine"]["cores"].get<int64_t>(), 0);
  EXPECT_GT(p["machine"]["threads"].get<int64_t>(), 0);
  EXPECT_EQ(p["machine"]["device"], "cpu");
  EXPECT_FALSE(p["machine"]["hostname"].get<std::string>().empty());
  EXPECT_EQ(p["data"]["source"], "files");
  // Every input, with the digest sha256sum computes.
  std::vector<std::string> roles;
  for (const json& f : p["inputs"]) {
    roles.push_back(f["role"]);
    EXPECT_EQ(f["sha256"], sha256sum(f["path"].get<std::string>())) << f["path"];
    EXPECT_EQ(f["bytes"], fs::file_size(f["path"].get<std::string>()));
  }
  EXPECT_EQ(roles, (std::vector<std::string>{"config", "data.reference.descriptors", "data.reference.positions",
                                             "data.reference.seq_bounds", "data.query.descriptors",
                                             "data.query.positions"}));
  EXPECT_EQ(p["hashing"]["files"], 6);
  EXPECT_TRUE(fs::exists(root / "run/.hash-cache.json"));
  EXPECT_TRUE(test::contains(train_log(), "input files: hashed 6"));

  // The checkpoint carries the training provenance and the best model's final recall.
  const LoadedCheckpoint best = load_checkpoint((root / "run/checkpoints/best.pt").string());
  EXPECT_TRUE(best.integrity.verified);
  const json training = json::parse(best.state.provenance_json);
  EXPECT_EQ(training["inputs"], p["inputs"]);
  EXPECT_TRUE(test::contains(training["config_yaml"], "name: prov"));
  const json results = json::parse(best.state.results_json);
  EXPECT_EQ(results["test"]["recall"], read_json(root / "run/metrics.json")["test"]["recall"]);
}

TEST_F(CliProvenance, EvalSaysWhichDataTrainedTheModelAndCachesHashes) {
  RunResult r = run("eval files.yaml --checkpoint run/checkpoints/best.pt --out ev");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(test::contains(r.output, "model trained on files: reference_descriptors.npy (sha256 " +
                                           sha256sum(root / "route/reference_descriptors.npy").substr(0, 12)));
  EXPECT_TRUE(test::contains(r.output, "(the data of this eval)"));
  const json m = read_json(root / "ev/metrics.json");
  EXPECT_TRUE(m["model"]["same_data_as_this_run"].get<bool>());
  EXPECT_EQ(m["model"]["training_data"][fs::absolute(root / "route/query_descriptors.npy").lexically_normal().string()],
            sha256sum(root / "route/query_descriptors.npy"));
  bool has_checkpoint = false;
  for (const json& f : m["provenance"]["inputs"]) {
    if (f["role"] != "checkpoint") continue;
    has_checkpoint = true;
    EXPECT_EQ(f["sha256"], sha256sum(root / "run/checkpoints/best.pt"));
  }
  EXPECT_TRUE(has_checkpoint);
  EXPECT_EQ(m["provenance"]["hashing"]["hashed"], 7);
  // The same eval again: every digest from the folder's cache, nothing read.
  r = run("eval files.yaml --checkpoint run/checkpoints/best.pt --out ev");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(test::contains(r.output, "input files: 7 SHA-256 digests from the cache"));
  EXPECT_EQ(read_json(root / "ev/metrics.json")["provenance"]["hashing"]["hashed"], 0);
}

TEST_F(CliProvenance, DamagedCheckpointIsRefusedByEveryCommand) {
  const fs::path bad = damaged_copy(root / "run/checkpoints/best.pt", root / "bad/best.pt");
  expect_one_line_error(run("eval files.yaml --checkpoint bad/best.pt --out ev_bad"), "bad/best.pt: damaged: checksum mismatch in model.linear.weight");
  EXPECT_FALSE(fs::exists(root / "ev_bad"));
  expect_one_line_error(run("export --checkpoint bad/best.pt --out bad.pt"), "checksum mismatch in model.linear.weight");
  EXPECT_FALSE(fs::exists(root / "bad.pt"));
  expect_one_line_error(run("match --reference route/reference_descriptors.npy --query route/query_descriptors.npy "
                            "--checkpoint bad/best.pt --out bad_m.npy"),
                        "checksum mismatch in model.linear.weight");
  expect_one_line_error(run("figures files.yaml --checkpoint bad/best.pt --out fig_bad"),
                        "checksum mismatch in model.linear.weight");
  expect_one_line_error(run("info bad/best.pt"), "bad/best.pt: damaged: checksum mismatch in model.linear.weight");
  // --resume reads last.pt.
  fs::copy(root / "run", root / "resume", fs::copy_options::recursive);
  damaged_copy(root / "run/checkpoints/last.pt", root / "resume/checkpoints/last.pt");
  expect_one_line_error(run("train files.yaml --resume resume"), "last.pt: damaged: checksum mismatch in model.linear.weight");
  // A run folder is described, and its damaged checkpoint named on the last line.
  const RunResult info = run("info resume");
  expect_one_line_error(info, "last.pt: damaged: checksum mismatch in model.linear.weight");
  EXPECT_TRUE(test::contains(info.output, "seqmatchnet run folder (train)"));
}

TEST_F(CliProvenance, TruncatedForeignAndMisplacedFilesGiveOneLine) {
  const std::string bytes = test::read_file((root / "run/checkpoints/best.pt").string());
  fs::create_directories(root / "odd");
  std::ofstream(root / "odd/truncated.pt", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  expect_one_line_error(run("eval files.yaml --checkpoint odd/truncated.pt"),
                        "odd/truncated.pt: not a seqmatchnet checkpoint, or damaged");
  expect_one_line_error(run("info odd/truncated.pt"), "odd/truncated.pt: not a seqmatchnet checkpoint or export, or damaged");
  ASSERT_EQ(run("export --checkpoint run/checkpoints/best.pt --out odd/model.pt").exit_code, 0);
  expect_one_line_error(run("eval files.yaml --checkpoint odd/model.pt"), "odd/model.pt: a TorchScript export");
  expect_one_line_error(run("match --reference route/reference_descriptors.npy --query route/query_descriptors.npy "
                            "--model run/checkpoints/best.pt --out m.npy"),
                        "best.pt: a training checkpoint, not a TorchScript export");
}

// Exports of the sequence descriptors: info says what they are (a damaged SeqNet names its
// conv.weight); match --model, which takes a frame transform, says why it refuses them.
TEST_F(CliProvenance, InfoDescribesSequenceDescriptorExportsAndMatchRefusesThem) {
  ASSERT_EQ(run("export --fixed delta --dim 16 --seq-len 3 --out delta.pt").exit_code, 0);
  RunResult r = run("info delta.pt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(test::contains(r.output, "delta.pt: seqmatchnet TorchScript export, checksums verified")) << r.output;
  EXPECT_TRUE(test::contains(r.output, "model:     delta, 16 -> 16 dims, sequence length 3")) << r.output;
  EXPECT_TRUE(test::contains(r.output, "data:      none: a fixed descriptor, nothing is trained")) << r.output;
  expect_one_line_error(run("match --reference route/reference_descriptors.npy --query route/query_descriptors.npy "
                            "--model delta.pt --out m.npy"),
                        "delta.pt: a delta export (one descriptor per window of frames), not a frame transform");

  r = run("train files.yaml --out s3 --set model.kind=seqnet --set model.kernel_size=2 --set train.epochs=1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(run("export --checkpoint s3/checkpoints/best.pt --out s3.pt").exit_code, 0);
  r = run("info s3.pt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(test::contains(r.output, "model:     seqnet (kernel 2), 16 -> 16 dims, sequence length 3")) << r.output;
  EXPECT_TRUE(test::contains(r.output, "recall:    val R@1")) << r.output;
  const json j = json::parse(run("info s3.pt --json").output);
  EXPECT_EQ(j["model"]["kind"], "seqnet");
  EXPECT_EQ(j["model"]["kernel_size"], 2);
  EXPECT_EQ(j["results"]["test"], read_json(root / "s3/metrics.json")["test"]["recall"]);

  std::string bytes = test::read_file((root / "s3.pt").string());
  const std::string needle =
      raw_bytes(load_checkpoint((root / "s3/checkpoints/best.pt").string()).sequence_descriptor()->conv()->weight);
  const size_t at = bytes.find(needle);
  ASSERT_NE(at, std::string::npos);
  bytes[at + needle.size() / 2] ^= 0x5a;
  std::ofstream(root / "damaged_s3.pt", std::ios::binary) << bytes;
  expect_one_line_error(run("info damaged_s3.pt"), "damaged_s3.pt: damaged: checksum mismatch in conv.weight");
}

TEST_F(CliProvenance, ExportCarriesProvenanceAndInfoDescribesEachKind) {
  ASSERT_EQ(run("export --checkpoint run/checkpoints/best.pt --out model.pt").exit_code, 0);
  const json train_metrics = read_json(root / "run/metrics.json");

  RunResult r = run("info model.pt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(test::contains(r.output, "model.pt: seqmatchnet TorchScript export, checksums verified"));
  EXPECT_TRUE(test::contains(r.output, "16 -> 16 dims, sequence length 3"));
  EXPECT_TRUE(test::contains(r.output, "reference_descriptors.npy"));
  r = run("info model.pt --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json e = json::parse(r.output);
  EXPECT_EQ(e["kind"], "export");
  EXPECT_EQ(e["checksum"], "verified");
  EXPECT_EQ(e["results"]["test"], train_metrics["test"]["recall"]);
  EXPECT_EQ(e["results"]["val"], train_metrics["val"]["recall"]);
  EXPECT_EQ(e["checkpoint"]["sha256"], sha256sum(root / "run/checkpoints/best.pt"));
  EXPECT_EQ(e["sha256"], sha256sum(root / "model.pt"));

  r = run("info run/checkpoints/best.pt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(test::contains(r.output, "best.pt: seqmatchnet checkpoint (format 2), checksums verified"));
  EXPECT_TRUE(test::contains(r.output, "splits:    train ref [0, 250) query [0, 250)"));
  EXPECT_TRUE(test::contains(r.output, "recall:    val R@1"));
  const json c = json::parse(run("info run/checkpoints/best.pt --json").output);
  EXPECT_EQ(c["kind"], "checkpoint");
  EXPECT_EQ(c["model"]["seq_len"], 3);
  EXPECT_EQ(c["results"]["test"], train_metrics["test"]["recall"]);

  r = run("info run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(test::contains(r.output, "run: seqmatchnet run folder (train)"));
  EXPECT_TRUE(test::contains(r.output, "unchanged)"));
  EXPECT_TRUE(test::contains(r.output, "best.pt (epoch"));
  const json f = json::parse(run("info run --json").output);
  EXPECT_EQ(f["kind"], "run folder");
  EXPECT_EQ(f["inputs"].size(), 6u);

  // A damaged export: refused by match --model and by info, one line naming the tensor.
  std::string bytes = test::read_file((root / "model.pt").string());
  const std::string needle = raw_bytes(load_checkpoint((root / "run/checkpoints/best.pt").string()).transform()->linear()->weight);
  const size_t at = bytes.find(needle);
  ASSERT_NE(at, std::string::npos);
  bytes[at + needle.size() / 2] ^= 0x5a;
  std::ofstream(root / "damaged_model.pt", std::ios::binary) << bytes;
  expect_one_line_error(run("match --reference route/reference_descriptors.npy --query route/query_descriptors.npy "
                            "--model damaged_model.pt --out m.npy"),
                        "damaged_model.pt: damaged: checksum mismatch in weight");
  expect_one_line_error(run("info damaged_model.pt"), "damaged_model.pt: damaged: checksum mismatch in weight");

  // Python sees the same attributes (Debian's python3-torch).
  if (std::system("/usr/bin/python3 -c 'import torch' >/dev/null 2>&1") != 0) GTEST_SKIP() << "no python3-torch";
  const std::string py = "/usr/bin/python3 -c \"import torch, json; m = torch.jit.load('model.pt'); "
                         "assert m.verify(); print(json.dumps({'test': {str(k): v for k, v in m.test_recall.items()}, "
                         "'files': sorted(m.training_data), 'version': m.seqmatchnet_version}))\"";
  const std::string cmd = "cd '" + root.string() + "' && " + py + " > py.txt 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << test::read_file((root / "py.txt").string());
  const json fromPython = json::parse(test::read_file((root / "py.txt").string()));
  EXPECT_EQ(fromPython["test"], train_metrics["test"]["recall"]);
  EXPECT_EQ(fromPython["files"].size(), 5u);
  EXPECT_EQ(fromPython["version"], SEQMATCHNET_PROJECT_VERSION);
}

}  // namespace cli_provenance_test
}  // namespace seqmatchnet
