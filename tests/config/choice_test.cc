// Typed choices (config/choice.h): spellings, parsing, messages, and YAML reading/writing.

#include "seqmatchnet/config/choice.h"

#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include "seqmatchnet/config/yaml_reader.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace choice_test {

enum class Colour { kRed, kGreen, kBlue };
constexpr std::array<Choice<Colour>, 3> choices(Colour) {
  return {{{Colour::kRed, "red"}, {Colour::kGreen, "green"}, {Colour::kBlue, "blue"}}};
}

enum class Pair { kOne, kTwo };
constexpr std::array<Choice<Pair>, 2> choices(Pair) { return {{{Pair::kOne, "one"}, {Pair::kTwo, "two"}}}; }

enum class NotAChoice { kA };

struct PaletteOptions {
  Colour colour = Colour::kGreen;
  Pair pair = Pair::kOne;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("colour", colour);
    v("pair", pair);
  }
};

TEST(Choice, OnlyEnumsWithATableAreChoices) {
  EXPECT_TRUE(is_choice_v<Colour>);
  EXPECT_FALSE(is_choice_v<NotAChoice>);
  EXPECT_FALSE(is_choice_v<int>);
}

TEST(Choice, NamesAndParsingRoundTrip) {
  for (Colour c : {Colour::kRed, Colour::kGreen, Colour::kBlue}) {
    EXPECT_EQ(parse_choice<Colour>(choice_name(c)), c);
  }
  EXPECT_EQ(choice_name(Colour::kBlue), "blue");
  EXPECT_FALSE(parse_choice<Colour>("Red").has_value());  // spellings are exact
  EXPECT_FALSE(parse_choice<Colour>("").has_value());
}

TEST(Choice, ListReadsAsEnglish) {
  EXPECT_EQ(choice_list<Colour>(), "red, green or blue");
  EXPECT_EQ(choice_list<Pair>(), "one or two");
  EXPECT_EQ(choice_names<Pair>(), (std::vector<std::string>{"one", "two"}));
}

TEST(Choice, UnknownSpellingNamesKeyAllowedValuesAndText) {
  EXPECT_EQ(test::error_of([] { parse_choice_or_throw<Colour>("purple", "paint.colour"); }),
            "paint.colour: expected red, green or blue, got 'purple'");
}

TEST(Choice, YamlReadsWritesAndRejects) {
  PaletteOptions o;
  YamlReader::read(YAML::Load("colour: blue\npair: two\n"), "paint", o);
  EXPECT_EQ(o.colour, Colour::kBlue);
  EXPECT_EQ(o.pair, Pair::kTwo);
  const YAML::Node written = YamlWriter::write(o);
  EXPECT_EQ(written["colour"].as<std::string>(), "blue");
  EXPECT_EQ(written["pair"].as<std::string>(), "two");

  PaletteOptions defaults;
  YamlReader::read(YAML::Load("{}"), "paint", defaults);
  EXPECT_EQ(defaults.colour, Colour::kGreen);

  PaletteOptions bad;
  EXPECT_EQ(test::error_of([&] { YamlReader::read(YAML::Load("colour: mauve"), "paint", bad); }),
            "paint.colour: expected red, green or blue, got 'mauve'");
  EXPECT_EQ(test::error_of([&] { YamlReader::read(YAML::Load("colour: [red]"), "paint", bad); }),
            "paint.colour: expected red, green or blue, found a list");
}

}  // namespace choice_test
}  // namespace seqmatchnet
