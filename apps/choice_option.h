#pragma once
// Typed choices (config/choice.h) as command-line options: the spelling becomes the enum, and
// any other text is refused in one line that lists the allowed ones.

#include <map>
#include <string>
#include <type_traits>

#include <CLI/CLI.hpp>

#include "seqmatchnet/config/choice.h"

namespace seqmatchnet::cli {

// Spelling -> value.
template <typename E>
std::map<std::string, E> choice_map() {
  std::map<std::string, E> out;
  for (const auto& c : choices(E{})) out.emplace(std::string(c.name), c.value);
  return out;
}

// Adds `--name` filling the choice `value`; any other text is refused with the allowed spellings:
// "--precision: expected auto, fp32 or bf16, got 'bf61'".
template <typename E>
CLI::Option* add_choice_option(CLI::App* cmd, const std::string& name, E& value, const std::string& help) {
  const std::map<std::string, E> spellings = choice_map<E>();
  const std::string allowed = choice_list<E>();
  auto to_value = [spellings, allowed](std::string& input) -> std::string {
    const auto it = spellings.find(input);
    if (it == spellings.end()) return "expected " + allowed + ", got '" + input + "'";
    input = std::to_string(static_cast<std::underlying_type_t<E>>(it->second));  // CLI11 reads an enum as its number
    return "";
  };
  CLI::Option* option = cmd->add_option(name, value, help)->transform(CLI::Validator(to_value, "{" + allowed + "}"));
  return option->default_str(choice_name(value));  // --help shows the spelling, not the enum's number
}

}  // namespace seqmatchnet::cli
