// YamlReader / YamlWriter / apply_override / load_yaml_file on a small Options struct of their
// own, so that these tests need nothing but seqmatchnet_core (no LibTorch).

#include "seqmatchnet/config/yaml_reader.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <initializer_list>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "seqmatchnet/common/error.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace yaml_reader_test {

struct DeepOptions {
  int64_t level = 1;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("level", level);
  }
};

struct InnerOptions {
  int64_t count = 3;
  double ratio = 0.5;
  std::string label = "inner";
  DeepOptions deep;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("count", count);
    v("ratio", ratio);
    v("label", label);
    v.section("deep", deep);
  }
};

struct TestOptions {
  bool flag = false;
  int64_t number = 7;
  double value = 1.5;
  std::string text = "hello";
  std::vector<int64_t> ints = {1, 2};
  std::vector<double> reals = {0.5};
  std::vector<std::string> words = {"a", "b"};
  InnerOptions inner;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("flag", flag);
    v("number", number);
    v("value", value);
    v("text", text);
    v("ints", ints);
    v("reals", reals);
    v("words", words);
    v.section("inner", inner);
  }
};

TestOptions read_text(const std::string& yaml) {
  TestOptions options;
  YamlReader::read(YAML::Load(yaml), "", options);
  return options;
}

// The message of the UserError that reading `yaml` throws ("" if none is thrown).
std::string read_error(const std::string& yaml) {
  return test::user_error_message([&] { read_text(yaml); });
}

// Each {yaml, message}: reading the yaml throws exactly that message.
void expect_read_errors(std::initializer_list<std::pair<std::string, std::string>> cases) {
  for (const auto& [yaml, message] : cases) EXPECT_EQ(read_error(yaml), message) << yaml;
}

std::string override_error(YAML::Node& root, const std::string& assignment) {
  return test::user_error_message([&] { apply_override(root, assignment); });
}

void expect_defaults_except_number(const TestOptions& o) {
  EXPECT_FALSE(o.flag);
  EXPECT_DOUBLE_EQ(o.value, 1.5);
  EXPECT_EQ(o.text, "hello");
  EXPECT_EQ(o.ints, (std::vector<int64_t>{1, 2}));
  EXPECT_EQ(o.reals, (std::vector<double>{0.5}));
  EXPECT_EQ(o.words, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(o.inner.count, 3);
  EXPECT_DOUBLE_EQ(o.inner.ratio, 0.5);
  EXPECT_EQ(o.inner.label, "inner");
  EXPECT_EQ(o.inner.deep.level, 1);
}

// ---- Reading -------------------------------------------------------------------------------

TEST(YamlReaderTest, MissingKeysKeepTheirDefaults) {
  const TestOptions o = read_text("number: 9\n");
  EXPECT_EQ(o.number, 9);
  expect_defaults_except_number(o);
}

TEST(YamlReaderTest, EmptyDocumentAndEmptySectionKeepAllDefaults) {
  const TestOptions a = read_text("");
  EXPECT_EQ(a.number, 7);
  expect_defaults_except_number(a);
  const TestOptions b = read_text("inner:\n");  // a section given as null
  EXPECT_EQ(b.number, 7);
  expect_defaults_except_number(b);
  const TestOptions c = read_text("inner: {deep: {}}\n");
  EXPECT_EQ(c.number, 7);
  expect_defaults_except_number(c);
}

TEST(YamlReaderTest, ReadsEveryFieldType) {
  const TestOptions o = read_text(
      "flag: true\n"
      "number: -42\n"
      "value: 1e-3\n"
      "text: some words\n"
      "ints: [3, 1, 4]\n"
      "reals: [2, 0.25]\n"
      "words: [x, 'y z']\n"
      "inner:\n"
      "  count: 11\n"
      "  ratio: 2\n"
      "  label: deep text\n"
      "  deep:\n"
      "    level: 5\n");
  EXPECT_TRUE(o.flag);
  EXPECT_EQ(o.number, -42);
  EXPECT_DOUBLE_EQ(o.value, 0.001);
  EXPECT_EQ(o.text, "some words");
  EXPECT_EQ(o.ints, (std::vector<int64_t>{3, 1, 4}));
  EXPECT_EQ(o.reals, (std::vector<double>{2.0, 0.25}));
  EXPECT_EQ(o.words, (std::vector<std::string>{"x", "y z"}));
  EXPECT_EQ(o.inner.count, 11);
  EXPECT_DOUBLE_EQ(o.inner.ratio, 2.0);
  EXPECT_EQ(o.inner.label, "deep text");
  EXPECT_EQ(o.inner.deep.level, 5);
}

TEST(YamlReaderTest, BoolSpellings) {
  EXPECT_TRUE(read_text("flag: true").flag);
  EXPECT_TRUE(read_text("flag: True").flag);
  EXPECT_TRUE(read_text("flag: yes").flag);
  EXPECT_FALSE(read_text("flag: false").flag);
  EXPECT_FALSE(read_text("flag: no").flag);
  EXPECT_FALSE(read_text("flag: False").flag);
}

TEST(YamlReaderTest, IntegersAreDecimalEvenWithLeadingZeros) {
  // YAML 1.2 (and every user): "010" is ten and "08" is eight, not octal / an error.
  EXPECT_EQ(read_text("number: 010").number, 10);
  EXPECT_EQ(read_text("number: 08").number, 8);
  EXPECT_EQ(read_text("number: +5").number, 5);
  EXPECT_EQ(read_text("number: 0x1F").number, 31);  // YAML 1.2 hexadecimal
  EXPECT_EQ(read_text("number: 0o17").number, 15);  // YAML 1.2 octal
  EXPECT_EQ(read_text("number: -0x10").number, -16);
  EXPECT_EQ(read_text("number: 9223372036854775807").number, INT64_MAX);
  EXPECT_EQ(read_text("number: -9223372036854775808").number, INT64_MIN);
  for (const char* bad : {"0x", "0o", "0o9", "0xg", "'0x 5'", "'- 5'", "+-5", "0x-5", "1_000"}) {
    EXPECT_NE(read_error(std::string("number: ") + bad).find("expected an integer"), std::string::npos) << bad;
  }
}

TEST(YamlReaderTest, UnknownTopLevelKeyIsNamed) {
  const std::string message = read_error("nmber: 3\n");
  EXPECT_EQ(message.rfind("nmber: unknown config key", 0), 0u) << message;
  EXPECT_NE(message.find("number"), std::string::npos) << "should list the known keys: " << message;
}

TEST(YamlReaderTest, UnknownNestedKeyNamesTheFullDottedPath) {
  const std::string message = read_error("inner:\n  cuont: 1\n");
  EXPECT_EQ(message.rfind("inner.cuont: unknown config key", 0), 0u) << message;
  EXPECT_NE(message.find("known keys of inner: count, ratio, label, deep"), std::string::npos) << message;

  const std::string deeper = read_error("inner:\n  deep:\n    levle: 2\n");
  EXPECT_EQ(deeper.rfind("inner.deep.levle: unknown config key", 0), 0u) << deeper;
  EXPECT_NE(deeper.find("known keys of inner.deep: level"), std::string::npos) << deeper;
}

TEST(YamlReaderTest, UnknownKeyAfterValidOnesIsStillRejected) {
  const std::string message = read_error("number: 3\ntext: ok\nbogus: 1\n");
  EXPECT_EQ(message.rfind("bogus: unknown config key", 0), 0u) << message;
}

TEST(YamlReaderTest, DuplicateKeyIsAnError) {
  // yaml-cpp would silently use the first of the two.
  expect_read_errors({
      {"number: 1\nflag: true\nnumber: 2\n", "number: given twice, expected each key once"},
      {"inner:\n  count: 1\n  count: 2\n", "inner.count: given twice, expected each key once"},
      {"inner: {count: 1}\ninner: {ratio: 2}\n", "inner: given twice, expected each key once"},
  });
}

TEST(YamlReaderTest, WrongTypeForBool) {
  expect_read_errors({
      {"flag: maybe", "flag: expected true or false, found 'maybe'"},
      {"flag: 1", "flag: expected true or false, found '1'"},
      {"flag: [true]", "flag: expected true or false, found a list"},
  });
}

TEST(YamlReaderTest, WrongTypeForInteger) {
  expect_read_errors({
      {"number: abc", "number: expected an integer, found 'abc'"},
      {"number: 1.5", "number: expected an integer, found '1.5'"},
      {"number: 12abc", "number: expected an integer, found '12abc'"},
      {"number: 99999999999999999999", "number: expected an integer, found '99999999999999999999'"},
      {"number: [1]", "number: expected an integer, found a list"},
      {"number: {a: 1}", "number: expected an integer, found a mapping"},
      {"number: ~", "number: expected an integer, found null"},
      {"inner: {count: x}", "inner.count: expected an integer, found 'x'"},
  });
}

TEST(YamlReaderTest, WrongTypeForDouble) {
  expect_read_errors({
      {"value: abc", "value: expected a number, found 'abc'"},
      {"value: nan", "value: expected a number, found 'nan'"},
      {"value: .inf", "value: expected a number, found '.inf'"},
      {"value: 1e999", "value: expected a number, found '1e999'"},
      {"value: [0.5]", "value: expected a number, found a list"},
      {"inner: {ratio: fast}", "inner.ratio: expected a number, found 'fast'"},
  });
}

TEST(YamlReaderTest, WrongTypeForStringAndSection) {
  expect_read_errors({
      {"text: [a, b]", "text: expected a string, found a list"},
      {"text: {a: b}", "text: expected a string, found a mapping"},
      {"inner: 5", "inner: expected a mapping of keys, found '5'"},
      {"inner: [1, 2]", "inner: expected a mapping of keys, found a list"},
      {"inner: {deep: 3}", "inner.deep: expected a mapping of keys, found '3'"},
  });
}

TEST(YamlReaderTest, WrongTypeForLists) {
  expect_read_errors({
      {"ints: 5", "ints: expected a list of integers, found '5'"},
      {"ints: [1, x, 3]", "ints[1]: expected an integer, found 'x'"},
      {"ints: [1, 2.5]", "ints[1]: expected an integer, found '2.5'"},
      {"reals: {a: 1}", "reals: expected a list of numbers, found a mapping"},
      {"reals: [0.5, nope]", "reals[1]: expected a number, found 'nope'"},
      {"words: hello", "words: expected a list of strings, found 'hello'"},
      {"words: [a, [b]]", "words[1]: expected a string, found a list"},
  });
}

TEST(YamlReaderTest, NullGivesEmptyStringAndEmptyLists) {
  const TestOptions o = read_text("text: ~\nints: null\nreals:\nwords: ~\ninner: {label: null}\n");
  EXPECT_EQ(o.text, "");
  EXPECT_TRUE(o.ints.empty());
  EXPECT_TRUE(o.reals.empty());
  EXPECT_TRUE(o.words.empty());
  EXPECT_EQ(o.inner.label, "");
  EXPECT_EQ(o.number, 7);
}

TEST(YamlReaderTest, EmptyFlowListGivesEmptyList) {
  const TestOptions o = read_text("ints: []\nwords: []\n");
  EXPECT_TRUE(o.ints.empty());
  EXPECT_TRUE(o.words.empty());
}

TEST(YamlReaderTest, ErrorsCarryThePrefixGivenToRead) {
  TestOptions options;
  try {
    YamlReader::read(YAML::Load("bogus: 1"), "outer", options);
    FAIL() << "expected a UserError";
  } catch (const UserError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("outer.bogus: unknown config key (known keys of outer:", 0), 0u) << e.what();
  }
  try {
    YamlReader::read(YAML::Load("number: x"), "outer", options);
    FAIL() << "expected a UserError";
  } catch (const UserError& e) {
    EXPECT_STREQ(e.what(), "outer.number: expected an integer, found 'x'");
  }
}

// ---- --set overrides ---------------------------------------------------------------------

TEST(ApplyOverrideTest, CreatesNestedMapsInAnEmptyTree) {
  YAML::Node root;
  apply_override(root, "inner.deep.level=4");
  ASSERT_TRUE(root.IsMap());
  ASSERT_TRUE(root["inner"].IsMap());
  ASSERT_TRUE(root["inner"]["deep"].IsMap());
  EXPECT_EQ(root["inner"]["deep"]["level"].as<std::string>(), "4");
  TestOptions o;
  YamlReader::read(root, "", o);
  EXPECT_EQ(o.inner.deep.level, 4);
  EXPECT_EQ(o.inner.count, 3);
}

TEST(ApplyOverrideTest, ParsesNumbersListsAndNull) {
  YAML::Node root = YAML::Load("number: 1\n");
  apply_override(root, "value=0.25");
  apply_override(root, "ints=[4, 5, 6]");
  apply_override(root, "reals=[1e-2]");
  apply_override(root, "words=[p, q]");
  apply_override(root, "text=");
  apply_override(root, "flag=true");
  TestOptions o;
  YamlReader::read(root, "", o);
  EXPECT_EQ(o.number, 1);
  EXPECT_DOUBLE_EQ(o.value, 0.25);
  EXPECT_EQ(o.ints, (std::vector<int64_t>{4, 5, 6}));
  EXPECT_EQ(o.reals, (std::vector<double>{0.01}));
  EXPECT_EQ(o.words, (std::vector<std::string>{"p", "q"}));
  EXPECT_EQ(o.text, "");
  EXPECT_TRUE(o.flag);
}

TEST(ApplyOverrideTest, ValueMayContainEqualsSign) {
  YAML::Node root;
  apply_override(root, "text=a=b");
  TestOptions o;
  YamlReader::read(root, "", o);
  EXPECT_EQ(o.text, "a=b");
}

TEST(ApplyOverrideTest, KeepsSiblingsAndReplacesTheValue) {
  YAML::Node root = YAML::Load("number: 3\ninner:\n  count: 2\n  ratio: 0.1\n");
  apply_override(root, "inner.count=9");
  apply_override(root, "number=11");
  apply_override(root, "number=12");  // later overrides win
  TestOptions o;
  YamlReader::read(root, "", o);
  EXPECT_EQ(o.number, 12);
  EXPECT_EQ(o.inner.count, 9);
  EXPECT_DOUBLE_EQ(o.inner.ratio, 0.1);
}

TEST(ApplyOverrideTest, FillsANullSection) {
  YAML::Node root = YAML::Load("inner:\n");
  apply_override(root, "inner.label=x");
  TestOptions o;
  YamlReader::read(root, "", o);
  EXPECT_EQ(o.inner.label, "x");
}

TEST(ApplyOverrideTest, RejectsMissingEqualsSign) {
  YAML::Node root;
  EXPECT_EQ(override_error(root, "inner.count"), "--set inner.count: expected key.path=value");
  EXPECT_EQ(override_error(root, "=5"), "--set =5: expected key.path=value");
  EXPECT_EQ(override_error(root, ""), "--set : expected key.path=value");
}

TEST(ApplyOverrideTest, RejectsEmptyKeyPartsAndScalarSections) {
  YAML::Node root = YAML::Load("number: 3\n");
  EXPECT_EQ(override_error(root, "inner..count=1"), "--set inner..count=1: empty key in 'inner..count'");
  EXPECT_EQ(override_error(root, "number.x=1"), "--set number.x=1: 'number' is not a section");
  const std::string bad_yaml = override_error(root, "ints=[1, 2");
  EXPECT_EQ(bad_yaml.rfind("--set ints=[1, 2: value is not valid YAML", 0), 0u) << bad_yaml;
}

TEST(ApplyOverrideTest, UnknownKeyFromOverrideIsReportedByTheReader) {
  YAML::Node root;
  apply_override(root, "inner.cuont=1");
  TestOptions o;
  try {
    YamlReader::read(root, "", o);
    FAIL() << "expected a UserError";
  } catch (const UserError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("inner.cuont: unknown config key", 0), 0u) << e.what();
  }
}

// ---- Writing -----------------------------------------------------------------------------

std::string emit(const YAML::Node& node) {
  YAML::Emitter out;
  out << node;
  return out.c_str();
}

TEST(YamlWriterTest, WritesEveryFieldIncludingDefaults) {
  const YAML::Node node = YamlWriter::write(TestOptions{});
  ASSERT_TRUE(node.IsMap());
  EXPECT_EQ(node.size(), 8u);
  EXPECT_EQ(node["number"].as<std::string>(), "7");
  EXPECT_EQ(node["text"].as<std::string>(), "hello");
  EXPECT_EQ(node["flag"].as<std::string>(), "false");
  ASSERT_TRUE(node["ints"].IsSequence());
  EXPECT_EQ(node["ints"].size(), 2u);
  ASSERT_TRUE(node["inner"]["deep"].IsMap());
  EXPECT_EQ(node["inner"]["deep"]["level"].as<std::string>(), "1");
}

TEST(YamlWriterTest, EmptyStringAndListsAreWrittenAsNull) {
  TestOptions o;
  o.text.clear();
  o.ints.clear();
  o.words.clear();
  const YAML::Node node = YamlWriter::write(o);
  EXPECT_TRUE(node["text"].IsNull());
  EXPECT_TRUE(node["ints"].IsNull());
  EXPECT_TRUE(node["words"].IsNull());
}

TEST(YamlWriterTest, RoundTripOfDefaults) {
  const TestOptions defaults;
  TestOptions back;
  back.number = -1;  // must be overwritten by the read
  back.text = "changed";
  YamlReader::read(YAML::Load(emit(YamlWriter::write(defaults))), "", back);
  EXPECT_EQ(back.number, 7);
  EXPECT_EQ(back.text, "hello");
  expect_defaults_except_number(back);
}

TEST(YamlWriterTest, RoundTripOfNonDefaultValues) {
  TestOptions o;
  o.flag = true;
  o.number = 9007199254740993;  // 2^53 + 1: not representable as a double
  o.value = 0.1;                // needs 17 significant digits to survive
  o.text = "a: b # not a comment";
  o.ints = {-3, 0, 1000000000000};
  o.reals = {1e-7, 3.0, 2.0 / 3.0};
  o.words = {"x y", "[z]", "p,q"};
  o.inner.count = 0;
  o.inner.ratio = -123.456;
  o.inner.label = "";
  o.inner.deep.level = 42;

  const std::string text = emit(YamlWriter::write(o));
  TestOptions back;
  YamlReader::read(YAML::Load(text), "", back);
  EXPECT_EQ(back.flag, o.flag) << text;
  EXPECT_EQ(back.number, o.number) << text;
  EXPECT_EQ(back.value, o.value) << text;  // exact, not approximate
  EXPECT_EQ(back.text, o.text) << text;
  EXPECT_EQ(back.ints, o.ints) << text;
  EXPECT_EQ(back.reals, o.reals) << text;
  EXPECT_EQ(back.words, o.words) << text;
  EXPECT_EQ(back.inner.count, o.inner.count) << text;
  EXPECT_EQ(back.inner.ratio, o.inner.ratio) << text;
  EXPECT_EQ(back.inner.label, o.inner.label) << text;
  EXPECT_EQ(back.inner.deep.level, o.inner.deep.level) << text;

  // Writing what was read gives the same text again.
  EXPECT_EQ(emit(YamlWriter::write(back)), text);
}

TEST(YamlWriterTest, RoundTripOfStringsThatLookLikeOtherTypes) {
  TestOptions o;
  o.text = "null";  // a string, not a null
  o.words = {"~", "true", "123"};
  o.inner.label = "Null";
  const std::string text = emit(YamlWriter::write(o));
  TestOptions back;
  YamlReader::read(YAML::Load(text), "", back);
  EXPECT_EQ(back.text, "null") << text;
  EXPECT_EQ(back.words, o.words) << text;
  EXPECT_EQ(back.inner.label, "Null") << text;
}

// ---- Files -------------------------------------------------------------------------------

class LoadYamlFileTest : public test::TempFolderTest {
 protected:
  LoadYamlFileTest() : TempFolderTest("seqmatchnet_yaml_") {}
  static std::string load_error(const std::string& path) {
    return test::user_error_message([&] { load_yaml_file(path); });
  }
};

TEST_F(LoadYamlFileTest, ReadsAMapping) {
  const YAML::Node node = load_yaml_file(write_file("ok.yaml", "number: 5\ninner: {count: 2}\n"));
  TestOptions o;
  YamlReader::read(node, "", o);
  EXPECT_EQ(o.number, 5);
  EXPECT_EQ(o.inner.count, 2);
}

TEST_F(LoadYamlFileTest, EmptyFileIsAnEmptyMapping) {
  const YAML::Node node = load_yaml_file(write_file("empty.yaml", ""));
  EXPECT_TRUE(node.IsMap());
  EXPECT_EQ(node.size(), 0u);
  const YAML::Node comments = load_yaml_file(write_file("comments.yaml", "# nothing here\n"));
  EXPECT_TRUE(comments.IsMap());
}

TEST_F(LoadYamlFileTest, MissingFileNamesThePath) {
  const std::string absent = path("absent.yaml");
  EXPECT_EQ(load_error(absent), absent + ": config file not found");
}

TEST_F(LoadYamlFileTest, SyntaxErrorNamesThePathAndLine) {
  const std::string path = write_file("bad.yaml", "number: 1\ninner: [1, 2\n");
  const std::string message = load_error(path);
  EXPECT_EQ(message.rfind(path + ":", 0), 0u) << message;
  EXPECT_NE(message.find("invalid YAML"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST_F(LoadYamlFileTest, TopLevelMustBeAMapping) {
  const std::string list = write_file("list.yaml", "- a\n- b\n");
  EXPECT_EQ(load_error(list), list + ": expected a YAML mapping at the top level");
  const std::string scalar = write_file("scalar.yaml", "just text\n");
  EXPECT_EQ(load_error(scalar), scalar + ": expected a YAML mapping at the top level");
}

TEST_F(LoadYamlFileTest, AFolderIsNotAConfigFile) {
  // An ifstream opens a folder without complaint and reads nothing: the config must not be
  // silently taken as empty (all defaults).
  const std::string message = load_error(dir().string());
  ASSERT_FALSE(message.empty()) << "a folder was accepted as an empty config";
  EXPECT_EQ(message.rfind(dir().string() + ":", 0), 0u) << message;
}

// ---- Lists and maps of sections, string maps, free-form mappings ----------------------------

struct CollectionOptions {
  std::vector<InnerOptions> items;
  std::map<std::string, DeepOptions> named;
  std::map<std::string, std::string> labels;
  YAML::Node extra;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v.sections("items", items);
    v.sections("named", named);
    v("labels", labels);
    v("extra", extra);
  }
};

CollectionOptions read_collections(const std::string& yaml) {
  CollectionOptions options;
  YamlReader::read(YAML::Load(yaml), "", options);
  return options;
}

TEST(YamlReaderTest, ReadsListsAndMapsOfSectionsStringMapsAndFreeFormMappings) {
  const CollectionOptions o = read_collections(
      "items: [{count: 5}, {label: second, deep: {level: 2}}]\n"
      "named: {b: {level: 4}, a: {}}\n"
      "labels: {x: one, y: 2}\n"
      "extra: {train: {epochs: 3}, eval.seq_len: 5}\n");
  ASSERT_EQ(o.items.size(), 2u);
  EXPECT_EQ(o.items[0].count, 5);
  EXPECT_EQ(o.items[0].label, "inner");  // each item starts from the struct's defaults
  EXPECT_EQ(o.items[1].label, "second");
  EXPECT_EQ(o.items[1].deep.level, 2);
  ASSERT_EQ(o.named.size(), 2u);
  EXPECT_EQ(o.named.at("a").level, 1);
  EXPECT_EQ(o.named.at("b").level, 4);
  EXPECT_EQ(o.labels, (std::map<std::string, std::string>{{"x", "one"}, {"y", "2"}}));
  EXPECT_EQ(o.extra["train"]["epochs"].as<int>(), 3);
  EXPECT_EQ(o.extra["eval.seq_len"].as<int>(), 5);

  const CollectionOptions empty = read_collections("items: []\nnamed:\nextra:\n");
  EXPECT_TRUE(empty.items.empty());
  EXPECT_TRUE(empty.named.empty());
  EXPECT_TRUE(empty.extra.IsMap());
  EXPECT_EQ(empty.extra.size(), 0u);
}

TEST(YamlReaderTest, CollectionErrorsNameTheItemAndKey) {
  const auto error = [](const std::string& yaml) {
    return test::user_error_message([&] { read_collections(yaml); });
  };
  EXPECT_EQ(error("items: [{}, {cuont: 1}]").rfind("items[1].cuont: unknown config key (known keys of items[1]: count,", 0),
            0u);
  EXPECT_EQ(error("named: {a: {lvl: 1}}"), "named.a.lvl: unknown config key (known keys of named.a: level)");
  EXPECT_EQ(error("items: [{}, 3]"), "items[1]: expected a mapping of keys, found '3'");
  EXPECT_EQ(error("items: {count: 1}"), "items: expected a list of mappings, found a mapping");
  EXPECT_EQ(error("named: [a]"), "named: expected a mapping, found a list");
  EXPECT_EQ(error("named: {a: {}, a: {}}"), "named.a: given twice, expected each key once");
  EXPECT_EQ(error("labels: {x: [1]}"), "labels.x: expected a string, found a list");
  EXPECT_EQ(error("labels: {x: 1, x: 2}"), "labels.x: given twice, expected each key once");
  EXPECT_EQ(error("extra: 3"), "extra: expected a mapping, found '3'");
}

TEST(YamlWriterTest, RoundTripOfCollections) {
  CollectionOptions o;
  o.items.resize(2);
  o.items[1].count = 9;
  o.named["k"].level = 6;
  o.labels = {{"x", "one"}};
  o.extra = YAML::Load("{a: {b: 1}}");
  const CollectionOptions back = read_collections(emit(YamlWriter::write(o)));
  ASSERT_EQ(back.items.size(), 2u);
  EXPECT_EQ(back.items[1].count, 9);
  EXPECT_EQ(back.named.at("k").level, 6);
  EXPECT_EQ(back.labels, o.labels);
  EXPECT_EQ(back.extra["a"]["b"].as<int>(), 1);
}

}  // namespace yaml_reader_test
}  // namespace seqmatchnet
