#include "seqmatchnet/localize/map_manifest.h"

#include <optional>
#include <type_traits>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

namespace {

using nlohmann::json;

// Reads manifest keys with one-line errors naming the file and the key.
class Reader {
 public:
  Reader(const json& j, std::string where, std::string prefix = "")
      : j_(j), where_(std::move(where)), prefix_(std::move(prefix)) {
    if (!j_.is_object()) fail("", "a JSON object");
  }

  template <typename T>
  T get(const char* key) const {
    const json& v = at(key);
    try {
      return v.get<T>();
    } catch (const json::exception&) {
      fail(key, std::string("a ") + type_name<T>() + ", found " + v.dump());
    }
  }
  template <typename T>
  T get_or(const char* key, T fallback) const {
    return j_.contains(key) && !j_.at(key).is_null() ? get<T>(key) : fallback;
  }
  template <typename E>
  E choice(const char* key) const {
    const std::string text = get<std::string>(key);
    const std::optional<E> value = parse_choice<E>(text);
    if (!value) fail(key, choice_list<E>() + ", found '" + text + "'");
    return *value;
  }
  Reader section(const char* key) const { return Reader(at(key), where_, name(key)); }
  bool has(const char* key) const { return j_.contains(key); }
  const json& at(const char* key) const {
    if (!j_.contains(key)) fail(key, "the key (the manifest lacks it)");
    return j_.at(key);
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw UserError(where_ + ": " + (key.empty() && prefix_.empty() ? std::string("manifest") : name(key)) +
                    ": expected " + what);
  }

 private:
  std::string name(const std::string& key) const { return prefix_.empty() ? key : key.empty() ? prefix_ : prefix_ + "." + key; }
  template <typename T>
  static const char* type_name() {
    if constexpr (std::is_same_v<T, bool>) return "boolean";
    else if constexpr (std::is_integral_v<T>) return "whole number";
    else if constexpr (std::is_floating_point_v<T>) return "number";
    else if constexpr (std::is_same_v<T, std::string>) return "string";
    else return "list or mapping of the documented kind";
  }

  const json& j_;
  std::string where_, prefix_;
};

json calibration_json(const MapCalibration& c) {
  if (!c.calibrated) return nullptr;
  return {{"target_precision", c.target_precision},
          {"threshold", c.threshold},
          {"precision", c.precision},
          {"recall", c.recall},
          {"frames", c.frames},
          {"with_true_match", c.with_true_match},
          {"accepted", c.accepted},
          {"query", c.query},
          {"query_sha256", c.query_sha256},
          {"curve", {{"precision", c.curve_precision}, {"recall", c.curve_recall}, {"threshold", c.curve_threshold}}}};
}

MapCalibration calibration_of(const Reader& parent, const char* key) {
  MapCalibration c;
  if (!parent.has(key) || parent.at(key).is_null()) return c;
  const Reader r = parent.section(key);
  c.calibrated = true;
  c.target_precision = r.get<double>("target_precision");
  c.threshold = r.get<double>("threshold");
  c.precision = r.get<double>("precision");
  c.recall = r.get<double>("recall");
  c.frames = r.get<int64_t>("frames");
  c.with_true_match = r.get<int64_t>("with_true_match");
  c.accepted = r.get<int64_t>("accepted");
  c.query = r.get_or<std::string>("query", "");
  c.query_sha256 = r.get_or<std::string>("query_sha256", "");
  if (r.has("curve")) {
    const Reader curve = r.section("curve");
    c.curve_precision = curve.get<std::vector<double>>("precision");
    c.curve_recall = curve.get<std::vector<double>>("recall");
    c.curve_threshold = curve.get<std::vector<double>>("threshold");
  }
  return c;
}

}  // namespace

json MapManifest::to_json() const {
  json j;
  j["format"] = "seqmatchnet map";
  j["format_version"] = format_version;
  j["model"] = {{"kind", choice_name(model)}, {"file", model == MapModelKind::kNone ? "" : "model.pt"}, {"sha256", model_sha256}};
  j["input"] = {{"kind", choice_name(input.kind)}, {"width", input.width},       {"height", input.height},
                {"patch", input.patch},            {"channels", input.channels}, {"dim", input.dim}};
  j["dim"] = dim;
  j["seq_len"] = seq_len;
  j["velocities"] = velocities;
  j["frames"] = frames;
  j["position_dims"] = position_dims;
  j["utm_zone"] = utm_zone;
  j["hemisphere"] = utm_zone == 0 ? "none" : north ? "north" : "south";
  j["has_timestamps"] = has_timestamps;
  j["radius"] = radius;
  j["embedding_precision"] = choice_name(embedding_precision);
  j["calibration"] = {{"track", calibration_json(track)}, {"global", calibration_json(global)}};
  j["provenance"] = provenance.is_null() ? json::object() : provenance;
  j["files"] = files;
  return j;
}

MapManifest MapManifest::from_json(const json& j, const std::string& where) {
  const Reader r(j, where);
  if (r.get_or<std::string>("format", "") != "seqmatchnet map") r.fail("format", "'seqmatchnet map' (not a map manifest)");
  MapManifest m;
  m.format_version = r.get<int64_t>("format_version");
  if (m.format_version != kFormatVersion) {
    r.fail("format_version", std::to_string(kFormatVersion) + " (this build reads maps of that version), found " +
                                 std::to_string(m.format_version));
  }
  const Reader model = r.section("model");
  m.model = model.choice<MapModelKind>("kind");
  m.model_sha256 = model.get<std::string>("sha256");
  const Reader input = r.section("input");
  m.input.kind = input.choice<MapInputKind>("kind");
  m.input.width = input.get<int64_t>("width");
  m.input.height = input.get<int64_t>("height");
  m.input.patch = input.get<int64_t>("patch");
  m.input.channels = input.get<int64_t>("channels");
  m.input.dim = input.get<int64_t>("dim");
  m.dim = r.get<int64_t>("dim");
  m.seq_len = r.get<int64_t>("seq_len");
  m.velocities = r.get<std::vector<double>>("velocities");
  m.frames = r.get<int64_t>("frames");
  m.position_dims = r.get<int64_t>("position_dims");
  m.utm_zone = r.get<int>("utm_zone");
  const std::string hemisphere = r.get<std::string>("hemisphere");
  m.north = hemisphere != "south";
  m.has_timestamps = r.get<bool>("has_timestamps");
  m.radius = r.get<double>("radius");
  m.embedding_precision = r.choice<Precision>("embedding_precision");
  const Reader calibration = r.section("calibration");
  m.track = calibration_of(calibration, "track");
  m.global = calibration_of(calibration, "global");
  m.provenance = r.get_or<json>("provenance", json::object());
  m.files = r.get<std::map<std::string, std::string>>("files");
  if (m.frames < 1) r.fail("frames", "at least 1 frame, found " + std::to_string(m.frames));
  if (m.dim < 1 || m.input.dim < 1) r.fail(m.dim < 1 ? "dim" : "input.dim", "a dimension >= 1");
  if (m.seq_len < 1) r.fail("seq_len", "a sequence length >= 1, found " + std::to_string(m.seq_len));
  if (m.position_dims != 1 && m.position_dims != 2) r.fail("position_dims", "1 or 2");
  if (m.utm_zone < 0 || m.utm_zone > 60) r.fail("utm_zone", "0 (none) or a UTM zone 1-60");
  if (!(m.radius > 0)) r.fail("radius", "a localisation radius > 0");
  if (m.model != MapModelKind::kNone && m.model_sha256.empty()) r.fail("model.sha256", "the SHA-256 of model.pt");
  return m;
}

}  // namespace seqmatchnet
