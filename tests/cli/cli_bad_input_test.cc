// The command line end to end on bad user input: every failure must be ONE line
// "seqmatchnet: error: <file or key>: <what was expected>", exit code 2, no stack trace, no
// abort, and nothing half-written left behind. Runs the real binary (SEQMATCHNET_BINARY) in a
// fresh temporary folder per test.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "seqmatchnet/common/matrix.h"
#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/data/io/npy.h"
#include "seqmatchnet/model/transform.h"
#include "seqmatchnet/model/checkpoint.h"
#include "seqmatchnet/train/train_options.h"
#include "tests/support/cli_run.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace cli_bad_input_test {

namespace fs = std::filesystem;
using test::expect_user_error;
using test::RunResult;

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// A .npy file with any header, for dtypes write_npy does not produce.
std::string npy_bytes(const std::string& descr, const std::string& shape, const std::string& data) {
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  const size_t unpadded = 10 + dict.size() + 1;
  dict += std::string((64 - unpadded % 64) % 64, ' ') + "\n";
  std::string out = std::string("\x93") + "NUMPY";
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(dict.size() & 0xff);
  out += static_cast<char>((dict.size() >> 8) & 0xff);
  return out + dict + data;
}

// [rows, dim] descriptors: a smooth random walk so that neighbouring frames look alike, and a
// query that is the reference plus a little noise (so matching works on clean data).
Matrix<float> random_descriptors(int64_t rows, int64_t dim, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  Matrix<float> m(rows, dim);
  for (int64_t r = 0; r < rows; ++r) {
    for (int64_t c = 0; c < dim; ++c) m(r, c) = normal(rng);
  }
  return m;
}

Matrix<double> frame_positions(int64_t rows) {
  Matrix<double> m(rows, 1);
  for (int64_t r = 0; r < rows; ++r) m(r, 0) = static_cast<double>(r);
  return m;
}

class CliBadInputTest : public test::TempFolderTest {
 protected:
  CliBadInputTest() : TempFolderTest("seqmatchnet_cli_") {}
  void TearDown() override {
    if (std::getenv("SEQMATCHNET_KEEP_TEST_DIRS")) return;  // for debugging a failure by hand
    TempFolderTest::TearDown();
  }

  // Runs `seqmatchnet ARGS` in the test's folder.
  RunResult run(const std::string& args) const { return test::run_seqmatchnet_in(dir(), args); }

  // No temporary (".tmp.") file anywhere under the test folder.
  void expect_no_temporaries() const {
    for (const auto& entry : fs::recursive_directory_iterator(dir())) {
      EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos)
          << "left behind: " << entry.path();
    }
  }

  std::string write_config(const std::string& name, const std::string& yaml) const {
    return write_file(name, yaml);
  }

  // A valid config on a tiny simulated route (fast to simulate).
  std::string synthetic_config(const std::string& extra = "") const {
    return write_config("synthetic.yaml",
                        "name: clitest\n"
                        "data:\n"
                        "  source: synthetic\n"
                        "  synthetic:\n"
                        "    reference_frames: 200\n"
                        "    dim: 16\n"
                        "eval:\n"
                        "  seq_len: 3\n"
                        "  recall_at: [1, 5]\n" +
                            extra);
  }

  // ref_*.npy and qry_*.npy: [frames, dim] descriptors and [frames, 1] frame-index positions.
  void write_files_dataset(int64_t frames = 40, int64_t dim = 8, int64_t query_dim = 8) const {
    write_npy(path("ref_desc.npy"), random_descriptors(frames, dim, 1));
    Matrix<float> query = random_descriptors(frames, dim, 1);
    std::mt19937 rng(2);
    std::normal_distribution<float> noise(0.0f, 0.05f);
    for (float& v : query.values) v += noise(rng);
    if (query_dim != dim) query = random_descriptors(frames, query_dim, 3);
    write_npy(path("qry_desc.npy"), query);
    write_npy(path("ref_pos.npy"), frame_positions(frames));
    write_npy(path("qry_pos.npy"), frame_positions(frames));
  }

  // A data.source: files config over the files of write_files_dataset.
  std::string files_config(const std::string& extra = "") const {
    return write_config("files.yaml",
                        "name: clitest\n"
                        "data:\n"
                        "  source: files\n"
                        "  reference:\n"
                        "    descriptors: " + path("ref_desc.npy") + "\n" +
                        "    positions: " + path("ref_pos.npy") + "\n" +
                        "  query:\n"
                        "    descriptors: " + path("qry_desc.npy") + "\n" +
                        "    positions: " + path("qry_pos.npy") + "\n" + extra +
                        "eval:\n"
                        "  seq_len: 5\n"
                        "  recall_at: [1, 5]\n");
  }

  // `eval CONFIG --out DIR/run` with extra arguments; checks no metrics.json was written.
  RunResult eval_failing(const std::string& config, const std::string& extra = "") const {
    const RunResult r = run("eval '" + config + "' --out '" + path("run") + "' " + extra);
    EXPECT_FALSE(fs::exists(path("run/metrics.json"))) << "a failed eval wrote metrics.json";
    expect_no_temporaries();
    return r;
  }

};

// ---- The config file ------------------------------------------------------------------------

TEST_F(CliBadInputTest, MissingConfigFile) {
  const RunResult r = eval_failing(path("nonexistent.yaml"));
  expect_user_error(r, {"nonexistent.yaml", "config file not found"});
}

TEST_F(CliBadInputTest, ConfigThatIsAFolder) {
  fs::create_directories(path("configs.d"));
  const RunResult r = eval_failing(path("configs.d"));
  expect_user_error(r, {"configs.d"});
}

TEST_F(CliBadInputTest, YamlSyntaxError) {
  const std::string config = write_config("broken.yaml", "name: x\neval:\n  recall_at: [1, 5\n");
  const RunResult r = eval_failing(config);
  expect_user_error(r, {"broken.yaml", "invalid YAML"});
}

TEST_F(CliBadInputTest, UnknownTopLevelKey) {
  const RunResult r = eval_failing(synthetic_config("bogus_key: 1\n"));
  expect_user_error(r, {"bogus_key", "unknown config key"});
}

TEST_F(CliBadInputTest, TypoInNestedKeyNamesTheDottedPath) {
  const RunResult r = eval_failing(synthetic_config("train:\n  lrr: 0.01\n"));
  expect_user_error(r, {"train.lrr", "unknown config key", "lr"});
}

TEST_F(CliBadInputTest, SectionGivenTwice) {
  const RunResult r = eval_failing(synthetic_config("train:\n  epochs: 1\ntrain:\n  epochs: 5\n"));
  expect_user_error(r, {"train", "given twice"});
}

TEST_F(CliBadInputTest, TypoInNestedKeyFromSet) {
  const RunResult r = eval_failing(synthetic_config(), "--set data.synthetic.dimm=8");
  expect_user_error(r, {"data.synthetic.dimm", "unknown config key"});
}

TEST_F(CliBadInputTest, WrongTypeInteger) {
  const RunResult r = eval_failing(synthetic_config("train:\n  epochs: abc\n"));
  expect_user_error(r, {"train.epochs", "expected an integer", "abc"});
}

TEST_F(CliBadInputTest, WrongTypeList) {
  const RunResult r = eval_failing(synthetic_config(), "--set eval.recall_at=5");
  expect_user_error(r, {"eval.recall_at", "expected a list of integers"});
}

TEST_F(CliBadInputTest, OutOfRangeLearningRate) {
  const RunResult r = eval_failing(synthetic_config("train:\n  lr: -1\n"));
  expect_user_error(r, {"train.lr", "positive"});
}

TEST_F(CliBadInputTest, OutOfRangeEvalSeqLen) {
  const RunResult r = eval_failing(synthetic_config(), "--set eval.seq_len=0");
  expect_user_error(r, {"eval.seq_len", ">= 1", "got 0"});
}

TEST_F(CliBadInputTest, OutOfRangeSyntheticDim) {
  const RunResult r = eval_failing(synthetic_config(), "--set data.synthetic.dim=0");
  expect_user_error(r, {"data.synthetic.dim", "got 0"});
}

TEST_F(CliBadInputTest, UnknownEnumValue) {
  const RunResult r = eval_failing(synthetic_config("train:\n  loss: foo\n"));
  expect_user_error(r, {"train.loss", "single or seqmatch", "foo"});
}

TEST_F(CliBadInputTest, UnknownDataSource) {
  const RunResult r = eval_failing(synthetic_config(), "--set data.source=file");
  expect_user_error(r, {"data.source", "synthetic, files or seqnet-release", "file"});
}

TEST_F(CliBadInputTest, SetWithoutEquals) {
  const RunResult r = eval_failing(synthetic_config(), "--set train.lr");
  expect_user_error(r, {"--set train.lr", "key.path=value"});
}

TEST_F(CliBadInputTest, SetBeforeTheConfigStillFindsTheConfig) {
  // `--set` takes one value per use; it must not swallow the config file that follows it.
  const std::string config = synthetic_config();
  const RunResult r = run("eval --set eval.seq_len=0 '" + config + "' --out '" + path("run") + "'");
  expect_user_error(r, {"eval.seq_len", "got 0"});
}

TEST_F(CliBadInputTest, UnknownCommandLineOption) {
  const RunResult r = eval_failing(synthetic_config(), "--bogus-option");
  expect_user_error(r, {"--bogus-option"});
}

TEST_F(CliBadInputTest, UnknownSubcommandAndBadSplitName) {
  // The list is the registered commands': every one of them, the newest included.
  expect_user_error(run("frobnicate"),
                    {"frobnicate: unknown command (expected train, eval, match, export", "describe", "dataset", " or "});
  // A command of subcommands says which it has, missing or misspelt.
  expect_user_error(run("dataset"), {"seqmatchnet dataset: expected a subcommand: images, bag, stub or db"});
  expect_user_error(run("dataset imgs --out x"), {"imgs: unknown subcommand (expected images, bag, stub or db"});
  expect_user_error(run("dataset --images x --out y"), {"seqmatchnet dataset: expected a subcommand"});
  const RunResult r = eval_failing(synthetic_config(), "--split everything");
  expect_user_error(r, {"--split: expected train, val or test, got 'everything'"});
}

TEST_F(CliBadInputTest, AChoiceOptionWithAnotherSpellingNamesTheAllowedOnes) {
  expect_user_error(run("match --reference a.npy --query b.npy --out o.npy --precision bf61"),
                    {"--precision: expected auto, fp32 or bf16, got 'bf61'"});
  expect_user_error(run("bench --shortlist --index kdtree"), {"--index: expected flat, ivf or hnsw, got 'kdtree'"});
}

TEST_F(CliBadInputTest, MissingRequiredArgument) {
  expect_user_error(run("eval"), {"config"});
  expect_user_error(run("match --reference a.npy --out o.npy"), {"--query"});
}

// ---- Data files -----------------------------------------------------------------------------

TEST_F(CliBadInputTest, FilesSourceWithoutDescriptorKey) {
  write_files_dataset();
  const RunResult r = eval_failing(files_config(), "--set data.query.descriptors=");
  expect_user_error(r, {"data.query.descriptors", "descriptor file"});
}

TEST_F(CliBadInputTest, MissingDescriptorFile) {
  write_files_dataset();
  fs::remove(path("qry_desc.npy"));
  const RunResult r = eval_failing(files_config());
  expect_user_error(r, {"qry_desc.npy", "not found"});
}

TEST_F(CliBadInputTest, TruncatedNpy) {
  write_files_dataset();
  fs::resize_file(path("ref_desc.npy"), fs::file_size(path("ref_desc.npy")) - 100);
  const RunResult r = eval_failing(files_config());
  expect_user_error(r, {"ref_desc.npy", "truncated"});
}

TEST_F(CliBadInputTest, NpyWithoutMagic) {
  write_files_dataset();
  write_text(path("ref_desc.npy"), "this is not a numpy file at all, just some text\n");
  const RunResult r = eval_failing(files_config());
  expect_user_error(r, {"ref_desc.npy", "not a NumPy .npy file"});
}

TEST_F(CliBadInputTest, Int32Descriptors) {
  write_files_dataset();
  write_text(path("ref_desc.npy"), npy_bytes("<i4", "(40, 8)", std::string(40 * 8 * 4, '\0')));
  const RunResult r = eval_failing(files_config());
  expect_user_error(r, {"ref_desc.npy", "float", "<i4"});
}

TEST_F(CliBadInputTest, OneDimensionalDescriptors) {
  write_files_dataset();
  write_text(path("ref_desc.npy"), npy_bytes("<f4", "(40,)", std::string(40 * 4, '\0')));
  const RunResult r = eval_failing(files_config());
  expect_user_error(r, {"ref_desc.npy", "2-D"});
}

TEST_F(CliBadInputTest, DescriptorsWithNaN) {
  write_files_dataset();
  Matrix<float> m = random_descriptors(40, 8, 1);
  m(17, 3) = std::numeric_limits<float>::quiet_NaN();
  write_npy(path("ref_desc.npy"), m);
  const RunResult r = eval_failing(files_config());
  expect_user_error(r, {"ref_desc.npy", "row 17", "NaN or Inf"});
}

TEST_F(CliBadInputTest, DescriptorsWithInf) {
  write_files_dataset();
  Matrix<float> m = random_descriptors(40, 8, 1);
  m(4, 0) = -std::numeric_limits<float>::infinity();
  write_npy(path("qry_desc.npy"), m);
  const RunResult r = eval_failing(files_config());
  expect_user_error(r, {"qry_desc.npy", "row 4", "NaN or Inf"});
}

TEST_F(CliBadInputTest, MissingHdf5Dataset) {
  write_files_dataset();
  write_matrix(path("data.h5:/desc"), random_descriptors(40, 8, 1));
  const RunResult r = eval_failing(files_config(), "--set 'data.reference.descriptors=" + path("data.h5:/other") + "'");
  expect_user_error(r, {"data.h5", "/other", "no such dataset"});
}

TEST_F(CliBadInputTest, TextPositionsWithAWord) {
  write_files_dataset();
  std::string table;
  for (int i = 0; i < 40; ++i) table += (i == 2 ? std::string("abc") : std::to_string(i)) + "\n";
  write_text(path("qry_pos.csv"), table);
  const RunResult r = eval_failing(files_config(), "--set 'data.query.positions=" + path("qry_pos.csv") + "'");
  expect_user_error(r, {"qry_pos.csv", "'abc' is not a number"});
}

TEST_F(CliBadInputTest, DescriptorsAsTextTable) {
  write_files_dataset();
  write_text(path("ref_desc.csv"), "1,2\n3,4\n");
  const RunResult r = eval_failing(files_config(), "--set 'data.reference.descriptors=" + path("ref_desc.csv") + "'");
  expect_user_error(r, {"ref_desc.csv", "not a text table"});
}

TEST_F(CliBadInputTest, SeqBoundsRowCountMismatch) {
  write_files_dataset();
  Matrix<int64_t> bounds(39, 2);
  for (int64_t i = 0; i < 39; ++i) bounds(i, 0) = 0, bounds(i, 1) = 39;
  write_npy(path("ref_bounds.npy"), bounds);
  const RunResult r = eval_failing(files_config(), "--set 'data.reference.seq_bounds=" + path("ref_bounds.npy") + "'");
  expect_user_error(r, {"ref_bounds.npy", "39", "40"});
}

TEST_F(CliBadInputTest, SequencesAllShorterThanSeqLen) {
  // 40 frames, but in sequences of 4: no window of 5 frames fits anywhere.
  write_files_dataset();
  Matrix<int64_t> bounds(40, 2);
  for (int64_t i = 0; i < 40; ++i) bounds(i, 0) = i / 4 * 4, bounds(i, 1) = i / 4 * 4 + 4;
  write_npy(path("ref_bounds.npy"), bounds);
  const RunResult r = eval_failing(files_config(), "--set 'data.reference.seq_bounds=" + path("ref_bounds.npy") + "'");
  expect_user_error(r, {"ref_bounds.npy", "longest sequence", "4 frames", "sequence length 5"});

  const RunResult m = run("match --reference '" + path("ref_desc.npy") + "' --reference-bounds '" +
                          path("ref_bounds.npy") + "' --query '" + path("qry_desc.npy") + "' --seq-len 5 --out '" +
                          path("distances.npy") + "'");
  expect_user_error(m, {"ref_bounds.npy", "longest sequence", "4 frames", "sequence length 5"});
  EXPECT_FALSE(fs::exists(path("distances.npy")));
}

TEST_F(CliBadInputTest, PositionsRowCountMismatch) {
  write_files_dataset();
  write_npy(path("qry_pos.npy"), frame_positions(39));
  const RunResult r = eval_failing(files_config());
  expect_user_error(r, {"qry_pos.npy", "39", "40"});
}

TEST_F(CliBadInputTest, PositionColumnsDifferBetweenTraversals) {
  write_files_dataset();
  write_npy(path("qry_pos.npy"), Matrix<double>(40, 2, 1.0));
  const RunResult r = eval_failing(files_config());
  expect_user_error(r, {"qry_pos.npy", "columns"});
}

TEST_F(CliBadInputTest, DescriptorDimensionDiffersBetweenTraversals) {
  write_files_dataset(40, 8, 6);
  const RunResult r = eval_failing(files_config());
  expect_user_error(r, {"qry_desc.npy", "6-D", "8-D"});
}

TEST_F(CliBadInputTest, SplitOutsideTheFile) {
  write_files_dataset();
  const std::string config = files_config(
      "  splits:\n"
      "    test:\n"
      "      reference: [0, 99999]\n"
      "      query: [0, 40]\n");
  const RunResult r = eval_failing(config, "--split test");
  expect_user_error(r, {"data.splits.test.reference", "outside", "40 frames"});
}

TEST_F(CliBadInputTest, SplitGivenForOneTraversalOnly) {
  write_files_dataset();
  const std::string config = files_config("  splits:\n    val:\n      reference: [0, 20]\n");
  const RunResult r = eval_failing(config, "--split val");
  expect_user_error(r, {"data.splits.val.query", "both traversals"});
}

TEST_F(CliBadInputTest, SplitWithBeginAfterEnd) {
  write_files_dataset();
  const std::string config = files_config("  splits:\n    test:\n      reference: [30, 10]\n      query: [0, 40]\n");
  const RunResult r = eval_failing(config);
  expect_user_error(r, {"data.splits.test.reference", "begin < end"});
}

TEST_F(CliBadInputTest, FewerFramesThanSeqLen) {
  write_files_dataset();
  const std::string config = files_config("  splits:\n    test:\n      reference: [0, 3]\n      query: [0, 3]\n");
  const RunResult r = eval_failing(config, "--split test");
  expect_user_error(r, {"data.splits.test.reference", "3 frames", "sequence length 5"});
}

TEST_F(CliBadInputTest, WholeTraversalShorterThanSeqLen) {
  // No split is set: the message names the file, not a split key the user never wrote.
  write_files_dataset(4, 8, 8);
  const RunResult r = eval_failing(files_config());
  expect_user_error(r, {"ref_desc.npy", "4 frames", "sequence length 5"});
  EXPECT_EQ(r.output.find("data.splits"), std::string::npos) << r.output;
}

// ---- match / export / checkpoints ---------------------------------------------------------

TEST_F(CliBadInputTest, MatchWithMissingQueryFile) {
  write_files_dataset();
  const RunResult r = run("match --reference '" + path("ref_desc.npy") + "' --query '" + path("missing_query.npy") +
                          "' --out '" + path("distances.npy") + "'");
  expect_user_error(r, {"missing_query.npy", "not found"});
  EXPECT_FALSE(fs::exists(path("distances.npy")));
  expect_no_temporaries();
}

TEST_F(CliBadInputTest, MatchWithDifferentDimensions) {
  write_files_dataset(40, 8, 6);
  const RunResult r = run("match --reference '" + path("ref_desc.npy") + "' --query '" + path("qry_desc.npy") +
                          "' --out '" + path("distances.npy") + "'");
  expect_user_error(r, {"qry_desc.npy", "6-D", "8-D"});
  EXPECT_FALSE(fs::exists(path("distances.npy")));
}

TEST_F(CliBadInputTest, MatchWithTooFewFrames) {
  write_files_dataset(3, 8, 8);
  const RunResult r = run("match --reference '" + path("ref_desc.npy") + "' --query '" + path("qry_desc.npy") +
                          "' --seq-len 5 --out '" + path("distances.npy") + "'");
  expect_user_error(r, {"ref_desc.npy", "3 frames", "sequence length 5"});
  EXPECT_FALSE(fs::exists(path("distances.npy")));
}

TEST_F(CliBadInputTest, MatchWithBadOutputType) {
  write_files_dataset();
  const RunResult r = run("match --reference '" + path("ref_desc.npy") + "' --query '" + path("qry_desc.npy") +
                          "' --out '" + path("distances.csv") + "'");
  expect_user_error(r, {"distances.csv", ".npy"});
  EXPECT_FALSE(fs::exists(path("distances.csv")));
}

TEST_F(CliBadInputTest, ExportWithMissingCheckpoint) {
  const RunResult r = run("export --checkpoint '" + path("nope.pt") + "' --out '" + path("model.pt") + "'");
  expect_user_error(r, {"nope.pt", "checkpoint not found"});
  EXPECT_FALSE(fs::exists(path("model.pt")));
}

TEST_F(CliBadInputTest, ExportWithAFileThatIsNotACheckpoint) {
  std::mt19937 rng(7);
  std::string noise(4096, '\0');
  for (char& c : noise) c = static_cast<char>(rng() & 0xff);
  write_text(path("random.pt"), noise);
  const RunResult r = run("export --checkpoint '" + path("random.pt") + "' --out '" + path("model.pt") + "'");
  expect_user_error(r, {"random.pt", "not a seqmatchnet checkpoint"});
  EXPECT_FALSE(fs::exists(path("model.pt")));
  expect_no_temporaries();
}

TEST_F(CliBadInputTest, ExportWithAnEmptyFile) {
  write_text(path("empty.pt"), "");
  const RunResult r = run("export --checkpoint '" + path("empty.pt") + "' --out '" + path("model.pt") + "'");
  expect_user_error(r, {"empty.pt", "not a seqmatchnet checkpoint"});
  EXPECT_FALSE(fs::exists(path("model.pt")));
}

TEST_F(CliBadInputTest, EvalCheckpointForOtherDimension) {
  write_files_dataset();
  CheckpointState state;
  state.seq_len = 5;
  state.optimizer = choice_name(OptimizerKind::kSgd);
  save_checkpoint(path("dim4.pt"), make_transform(ModelOptions{}, 4), nullptr, state);
  const RunResult r = eval_failing(files_config(), "--checkpoint '" + path("dim4.pt") + "'");
  expect_user_error(r, {"dim4.pt", "4-D", "8-D"});
}

TEST_F(CliBadInputTest, TrainResumeOfAFolderWithoutCheckpoint) {
  const RunResult r = run("train '" + synthetic_config() + "' --resume '" + path("no_such_run") + "'");
  expect_user_error(r, {"no_such_run", "last.pt", "checkpoint not found"});
  EXPECT_FALSE(fs::exists(path("no_such_run"))) << "a failed --resume created the run folder";
  expect_no_temporaries();
}

TEST_F(CliBadInputTest, EvalWithMissingCheckpoint) {
  write_files_dataset();
  const RunResult r = eval_failing(files_config(), "--checkpoint '" + path("absent.pt") + "'");
  expect_user_error(r, {"absent.pt", "checkpoint not found"});
}

// ---- Accepted input -------------------------------------------------------------------------

void expect_finite_numbers(const nlohmann::json& j, const std::string& where) {
  if (j.is_number()) {
    EXPECT_TRUE(std::isfinite(j.get<double>())) << where;
  } else if (j.is_null()) {
    ADD_FAILURE() << where << " is null (NaN is written as null)";
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) expect_finite_numbers(j[i], where + "[" + std::to_string(i) + "]");
  } else if (j.is_object()) {
    for (const auto& [key, value] : j.items()) {
      if (where.empty() && key == "checkpoint") continue;  // null: raw descriptors
      expect_finite_numbers(value, where.empty() ? key : where + "." + key);
    }
  }
}

TEST_F(CliBadInputTest, AllZeroDescriptorRowsAreAcceptedWithAWarning) {
  write_files_dataset();
  Matrix<float> ref = random_descriptors(40, 8, 1);
  for (int64_t c = 0; c < 8; ++c) ref(3, c) = ref(20, c) = 0.0f;
  write_npy(path("ref_desc.npy"), ref);
  const RunResult r = run("eval '" + files_config() + "' --out '" + path("run") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 all-zero descriptor rows"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ref_desc.npy"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("error"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("nan"), std::string::npos) << r.output;
  ASSERT_TRUE(fs::exists(path("run/metrics.json"))) << r.output;
  const std::string text = test::read_file(path("run/metrics.json"));
  EXPECT_EQ(text.find("NaN"), std::string::npos) << text;
  EXPECT_EQ(text.find(": nan"), std::string::npos) << text;  // a value; "provenance" holds the letters
  EXPECT_EQ(text.find("-nan"), std::string::npos) << text;
  const nlohmann::json metrics = nlohmann::json::parse(text);
  ASSERT_TRUE(metrics.is_object());
  EXPECT_FALSE(metrics.empty());
  expect_finite_numbers(metrics, "");
  EXPECT_TRUE(fs::exists(path("run/config.yaml")));
  expect_no_temporaries();
}

TEST_F(CliBadInputTest, AllZeroDescriptorRowsGiveFiniteMatchDistances) {
  write_files_dataset();
  Matrix<float> ref = random_descriptors(40, 8, 1);
  Matrix<float> qry = random_descriptors(40, 8, 1);
  for (int64_t c = 0; c < 8; ++c) ref(0, c) = ref(21, c) = qry(21, c) = qry(39, c) = 0.0f;
  write_npy(path("ref_desc.npy"), ref);
  write_npy(path("qry_desc.npy"), qry);
  const RunResult r = run("match --reference '" + path("ref_desc.npy") + "' --query '" + path("qry_desc.npy") +
                          "' --seq-len 1 --out '" + path("distances.npy") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 all-zero descriptor rows"), std::string::npos) << r.output;
  const Matrix<float> d = read_npy_float32(path("distances.npy"));
  ASSERT_EQ(d.rows, 40);
  ASSERT_EQ(d.cols, 40);
  for (float v : d.values) ASSERT_TRUE(std::isfinite(v)) << "non-finite sequence distance";
  // A zero row is equally far (sqrt 2 after normalisation to zero) from every unit frame: in bf16
  // (precision auto on a CPU with bf16 instructions) up to the rounding of the other's norm.
  EXPECT_NEAR(d(0, 0), std::sqrt(2.0f), 3e-3f);
  EXPECT_NEAR(d(21, 5), std::sqrt(2.0f), 3e-3f);
  // Identical frames are at distance 0.
  EXPECT_NEAR(d(5, 5), 0.0f, 1e-3f);
  expect_no_temporaries();
}

TEST_F(CliBadInputTest, ValidSyntheticConfigRuns) {
  // The base config of the failure cases above is itself fine: their errors come from the
  // one bad value each adds.
  const RunResult r = run("eval '" + synthetic_config() + "' --out '" + path("run") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(path("run/metrics.json")));
  EXPECT_EQ(r.output.find("seqmatchnet: error"), std::string::npos) << r.output;
}

// ---- reproduce -------------------------------------------------------------------------------

TEST_F(CliBadInputTest, ReproduceMissingSuiteAndUnknownSuiteKey) {
  expect_user_error(run("reproduce '" + path("nope.yaml") + "' --out '" + path("r") + "'"), {"nope.yaml"});
  write_file("suite.yaml", "title: t\ndatasets: {a: {stand_ins: [x]}}\ncolumns: [{name: A, test: a}]\n"
                           "rows: [{name: r}]\ncolums: []\n");
  expect_user_error(run("reproduce '" + path("suite.yaml") + "' --out '" + path("r") + "'"), {"suite.yaml", "colums", "unknown config key"});
  EXPECT_FALSE(fs::exists(path("r")));
}

TEST_F(CliBadInputTest, ReproduceWithAMissingStandIn) {
  write_file("suite.yaml", "title: t\ndatasets: {a: {stand_ins: [gone]}}\ncolumns: [{name: A, test: a}]\n"
                           "rows: [{name: r, train: none}]\n");
  expect_user_error(run("reproduce '" + path("suite.yaml") + "' --synthetic --out '" + path("r") + "'"),
                    {"stand-ins/gone.yaml", "not found"});
}

}  // namespace cli_bad_input_test
}  // namespace seqmatchnet

namespace seqmatchnet {
namespace cli_bad_input_test {

// eval.recall_at without 20: train's closing table shows the N it computed instead of failing
// with "internal error: Recall@20 was not computed".
TEST_F(CliBadInputTest, TrainTableUsesTheRecallAtItComputed) {
  const RunResult r = run("train '" + synthetic_config() +
                          "' --set train.epochs=1 --set 'data.splits.train={reference: [0, 150], query: [0, 150]}' "
                          "--set 'data.splits.test={reference: [150, 200], query: [150, 195]}' --out run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("R@5"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("R@20"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
}

}  // namespace cli_bad_input_test
}  // namespace seqmatchnet
