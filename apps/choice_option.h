#pragma once
// Typed choices (config/choice.h) as command-line options: CLI11 maps the spelling to the enum
// and rejects any other text, listing the allowed ones.

#include <map>
#include <string>

#include <CLI/CLI.hpp>

#include "seqmatchnet/config/choice.h"

namespace seqmatchnet::cli {

// Spelling -> value, for CLI::CheckedTransformer.
template <typename E>
std::map<std::string, E> choice_map() {
  std::map<std::string, E> out;
  for (const auto& c : choices(E{})) out.emplace(std::string(c.name), c.value);
  return out;
}

// Adds `--name` filling the choice `value`.
template <typename E>
CLI::Option* add_choice_option(CLI::App* cmd, const std::string& name, E& value, const std::string& help) {
  return cmd->add_option(name, value, help)->transform(CLI::CheckedTransformer(choice_map<E>()));
}

}  // namespace seqmatchnet::cli
