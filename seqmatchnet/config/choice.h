#pragma once
// Typed choices: enums whose values have one spelling in configs, on the command line, in logs
// and in reports.
//
// An enum becomes a choice by declaring, in its own namespace next to it, a function found by
// argument-dependent lookup that lists every value with its spelling:
//
//   enum class Loss { kSingle, kSeqMatch };
//   constexpr std::array<Choice<Loss>, 2> choices(Loss) {
//     return {{{Loss::kSingle, "single"}, {Loss::kSeqMatch, "seqmatch"}}};
//   }
//
// Then choice_name(Loss::kSingle) == "single", parse_choice<Loss>("seqmatch") == kSeqMatch, and
// the YAML reader (config/yaml_reader.h) reads and writes Loss fields, rejecting any other text
// with "train.loss: expected single or seqmatch, got 'foo'". The spelling table is the single
// place a value's name is written.

#include <array>
#include <cstddef>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

template <typename E>
struct Choice {
  E value;
  std::string_view name;
};

namespace choice_detail {
template <typename E, typename = void>
struct IsChoice : std::false_type {};
template <typename E>
struct IsChoice<E, std::void_t<decltype(choices(std::declval<E>()))>> : std::is_enum<E> {};
}  // namespace choice_detail

// True for enums that declare choices(E).
template <typename E>
inline constexpr bool is_choice_v = choice_detail::IsChoice<E>::value;

// The spelling of `value` ("seqmatch").
template <typename E, std::enable_if_t<is_choice_v<E>, int> = 0>
std::string choice_name(E value) {
  for (const auto& c : choices(E{})) {
    if (c.value == value) return std::string(c.name);
  }
  return "<invalid " + std::to_string(static_cast<long long>(value)) + ">";  // only an out-of-range cast gets here
}

// "single or seqmatch", "flat, ivf or hnsw": the allowed spellings, for messages and --help.
template <typename E, std::enable_if_t<is_choice_v<E>, int> = 0>
std::string choice_list() {
  const auto all = choices(E{});
  std::string out;
  for (size_t i = 0; i < all.size(); ++i) {
    if (i > 0) out += i + 1 == all.size() ? " or " : ", ";
    out += all[i].name;
  }
  return out;
}

// The value spelled `text`, or nullopt.
template <typename E, std::enable_if_t<is_choice_v<E>, int> = 0>
std::optional<E> parse_choice(std::string_view text) {
  for (const auto& c : choices(E{})) {
    if (c.name == text) return c.value;
  }
  return std::nullopt;
}

// The value spelled `text`; UserError("<key>: expected single or seqmatch, got '<text>'") otherwise.
// `key` names where the text came from (a config key or a command-line option).
template <typename E, std::enable_if_t<is_choice_v<E>, int> = 0>
E parse_choice_or_throw(std::string_view text, const std::string& key) {
  if (const std::optional<E> v = parse_choice<E>(text)) return *v;
  throw UserError(key + ": expected " + choice_list<E>() + ", got '" + std::string(text) + "'");
}

// Every spelling, in declaration order (for CLI11's IsMember checks and tests).
template <typename E, std::enable_if_t<is_choice_v<E>, int> = 0>
std::vector<std::string> choice_names() {
  std::vector<std::string> out;
  for (const auto& c : choices(E{})) out.emplace_back(c.name);
  return out;
}

// Writes the spelling, so that choices print as they are written in configs (logs, test output).
template <typename E, std::enable_if_t<is_choice_v<E>, int> = 0>
std::ostream& operator<<(std::ostream& out, E value) {
  return out << choice_name(value);
}

}  // namespace seqmatchnet
