#pragma once
// Any Options struct (config/fields.h: visit_fields) as a JSON object, for provenance records
// that need typed values (numbers stay numbers) rather than YAML text.

#include <nlohmann/json.hpp>

#include "seqmatchnet/config/choice.h"

namespace seqmatchnet {

class JsonWriter {
 public:
  template <typename T>
  void operator()(const char* key, T& field) {
    if constexpr (is_choice_v<T>) {
      json_[key] = choice_name(field);  // as spelled in configs, not the enum's number
    } else {
      json_[key] = field;
    }
  }

  template <typename Options>
  void section(const char* key, Options& options) {
    json_[key] = write(options);
  }

  template <typename Options>
  static nlohmann::json write(const Options& options) {
    JsonWriter writer;
    const_cast<Options&>(options).visit_fields(writer);  // visit_fields only reads here
    return writer.json_;
  }

 private:
  nlohmann::json json_ = nlohmann::json::object();
};

}  // namespace seqmatchnet
