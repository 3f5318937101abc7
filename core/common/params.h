// Parameter descriptor tables: one table per Params struct drives JSON (de)serialisation, the
// CLI's `--group.name=value` flags, `swan params` and the GUI's parameter forms.
//
// A Params struct is a plain aggregate whose member initialisers are its documented defaults.
// Beside it, a function returns its ParamTable, listing each field once with its name, unit,
// range and one-line doc:
//
//   struct TrackParams {
//     double repel_weight = 0.37406;
//     int horizon_frames = 2;
//     Expected<void> Validate() const;  // optional: cross-field checks
//   };
//   const ParamTable<TrackParams>& TrackParamTable() {
//     static const auto table = ParamTable<TrackParams>("track")
//         .Double("repel_weight", &TrackParams::repel_weight, "", 0.0, 10.0, "w_repel of eq. 3")
//         .Int("horizon_frames", &TrackParams::horizon_frames, "frames", 2, 16, "h");
//     return table;
//   }
//
// Names are snake_case in JSON ("repel_weight") and kebab-case on the command line
// (`--track.repel-weight=0.4`); both spellings are accepted everywhere. Every failure names the
// group, the field, the offending value and the allowed range, and unknown keys are errors (with
// a suggestion), never silently ignored.
#pragma once

#include <concepts>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/common/error.h"

namespace swan {

enum class ParamType { kBool, kInt, kDouble, kString, kEnum };

std::string_view ParamTypeName(ParamType type);

// The type-erased description of one parameter.
struct ParamInfo {
  std::string name;  // snake_case
  ParamType type = ParamType::kDouble;
  std::string unit;  // "" when dimensionless
  nlohmann::json default_value;
  std::optional<double> min;         // inclusive, numeric types only
  std::optional<double> max;         // inclusive, numeric types only
  std::vector<std::string> choices;  // kEnum only
  std::string doc;

  // "repel-weight"
  [[nodiscard]] std::string CliName() const;
  // "[0, 10]", "one of: dis, pyrlk", "true or false", "any text".
  [[nodiscard]] std::string AllowedText() const;
};

// snake_case <-> kebab-case.
std::string ToKebab(std::string_view name);
std::string ToSnake(std::string_view name);

// A parameter that no longer exists. project.json files written before it was retired still
// load: Normalize drops it (its value no longer means anything); a command-line flag naming it
// fails with `note`, which says what replaced it.
struct RetiredParam {
  std::string name;  // snake_case
  std::string note;  // "replaced by plan.target_spacing_m: ..."
};

// The type-erased schema of one group (a stage's Params, or the project settings).
class ParamSchema {
 public:
  ParamSchema() = default;
  ParamSchema(std::string group, std::vector<ParamInfo> params,
              std::vector<RetiredParam> retired = {})
      : group_(std::move(group)), params_(std::move(params)), retired_(std::move(retired)) {}

  [[nodiscard]] const std::string& Group() const { return group_; }
  [[nodiscard]] const std::vector<ParamInfo>& Params() const { return params_; }
  // Accepts snake_case or kebab-case; nullptr if unknown.
  [[nodiscard]] const ParamInfo* Find(std::string_view name) const;
  [[nodiscard]] nlohmann::json Defaults() const;
  [[nodiscard]] const std::vector<RetiredParam>& Retired() const { return retired_; }
  // The retired parameter `name` (either spelling); nullptr if it is not one.
  [[nodiscard]] const RetiredParam* FindRetired(std::string_view name) const;

  // Checks `values` (a JSON object, possibly partial) against the schema and returns a complete
  // object with defaults filled in and keys in snake_case; retired keys are dropped. Fails
  // (kInvalidParams) on a non-object, an unknown key, a wrong type, a non-finite number, an
  // out-of-range value or an unknown enum choice. `where` prefixes the message, e.g. "project.json:
  // stages.track.params".
  [[nodiscard]] Expected<nlohmann::json> Normalize(const nlohmann::json& values,
                                                   std::string_view where) const;

  // Parses the text of a command-line value ("0.4", "true", "dis") as `name`'s type; range checks
  // happen in Normalize.
  [[nodiscard]] Expected<nlohmann::json> ParseText(std::string_view name,
                                                   std::string_view text) const;

  // Checks one already-typed value (type, finiteness, range, choices).
  [[nodiscard]] Expected<void> CheckValue(const ParamInfo& info, const nlohmann::json& value,
                                          std::string_view where) const;

 private:
  std::string group_;
  std::vector<ParamInfo> params_;
  std::vector<RetiredParam> retired_;
};

template <typename P>
class ParamTable {
 public:
  explicit ParamTable(std::string group) : group_(std::move(group)) {}

  ParamTable&& Double(std::string name, double P::*field, std::string unit, double min, double max,
                      std::string doc) && {
    ParamInfo info = Info(std::move(name), ParamType::kDouble, std::move(unit), std::move(doc));
    info.min = min;
    info.max = max;
    info.default_value = P{}.*field;
    Add(
        std::move(info), [field](const P& p) { return nlohmann::json(p.*field); },
        [field](P& p, const nlohmann::json& v) { p.*field = v.get<double>(); });
    return std::move(*this);
  }

  template <std::integral I>
  requires(!std::same_as<I, bool>) ParamTable &&
      Int(std::string name, I P::*field, std::string unit, I min, I max, std::string doc) && {
    ParamInfo info = Info(std::move(name), ParamType::kInt, std::move(unit), std::move(doc));
    info.min = static_cast<double>(min);
    info.max = static_cast<double>(max);
    info.default_value = P{}.*field;
    Add(
        std::move(info), [field](const P& p) { return nlohmann::json(p.*field); },
        [field](P& p, const nlohmann::json& v) { p.*field = v.get<I>(); });
    return std::move(*this);
  }

  ParamTable&& Bool(std::string name, bool P::*field, std::string doc) && {
    ParamInfo info = Info(std::move(name), ParamType::kBool, "", std::move(doc));
    info.default_value = P{}.*field;
    Add(
        std::move(info), [field](const P& p) { return nlohmann::json(p.*field); },
        [field](P& p, const nlohmann::json& v) { p.*field = v.get<bool>(); });
    return std::move(*this);
  }

  ParamTable&& String(std::string name, std::string P::*field, std::string doc) && {
    ParamInfo info = Info(std::move(name), ParamType::kString, "", std::move(doc));
    info.default_value = P{}.*field;
    Add(
        std::move(info), [field](const P& p) { return nlohmann::json(p.*field); },
        [field](P& p, const nlohmann::json& v) { p.*field = v.get<std::string>(); });
    return std::move(*this);
  }

  // An enumeration stored as its name in JSON. `choices` lists every value with its name.
  template <typename E>
  ParamTable&& Enum(std::string name, E P::*field, std::vector<std::pair<E, std::string>> choices,
                    std::string doc) && {
    ParamInfo info = Info(std::move(name), ParamType::kEnum, "", std::move(doc));
    for (const auto& [value, text] : choices) info.choices.push_back(text);
    info.default_value = NameOf(choices, P{}.*field);
    Add(
        std::move(info),
        [field, choices](const P& p) { return nlohmann::json(NameOf(choices, p.*field)); },
        [field, choices](P& p, const nlohmann::json& v) {
          for (const auto& [value, text] : choices) {
            if (text == v.get<std::string>()) p.*field = value;
          }
        });
    return std::move(*this);
  }

  // Adds every field of `sub` (the table of a nested Params struct held in `member`), with its
  // name prefixed by `prefix` ("comfy_" + "url" -> "comfy_url"). Lets one stage combine the
  // parameters of its backends while each backend keeps its own table.
  template <typename S>
  ParamTable&& Include(S P::*member, const ParamTable<S>& sub, const std::string& prefix) && {
    for (std::size_t i = 0; i < sub.fields_.size(); ++i) {
      ParamInfo info = sub.Schema().Params()[i];
      info.name = prefix + info.name;
      info.default_value = sub.fields_[i].get(P{}.*member);
      auto get = sub.fields_[i].get;
      auto set = sub.fields_[i].set;
      Add(
          std::move(info), [member, get](const P& p) { return get(p.*member); },
          [member, set](P& p, const nlohmann::json& v) { set(p.*member, v); });
    }
    return std::move(*this);
  }

  // A parameter that no longer exists (see RetiredParam).
  ParamTable&& Retired(std::string name, std::string note) && {
    std::vector<RetiredParam> retired = schema_.Retired();
    retired.push_back(RetiredParam{ToSnake(name), std::move(note)});
    schema_ = ParamSchema(group_, schema_.Params(), std::move(retired));
    return std::move(*this);
  }

  [[nodiscard]] const ParamSchema& Schema() const { return schema_; }
  [[nodiscard]] const std::string& Group() const { return group_; }

  [[nodiscard]] nlohmann::json ToJson(const P& params) const {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& field : fields_) out[field.name] = field.get(params);
    return out;
  }

  // Normalises `values` through the schema, assigns the fields, then runs P::Validate() where P
  // has one.
  [[nodiscard]] Expected<P> FromJson(const nlohmann::json& values,
                                     std::string_view where = {}) const {
    auto normalized = schema_.Normalize(values, where.empty() ? std::string_view(group_) : where);
    if (!normalized) return tl::unexpected<Error>(normalized.error());
    P params{};
    for (const auto& field : fields_) field.set(params, normalized->at(field.name));
    if constexpr (requires(const P& p) {
                    { p.Validate() } -> std::same_as<Expected<void>>;
                  }) {
      if (auto ok = params.Validate(); !ok) {
        return tl::unexpected<Error>(ok.error().WithContext(where.empty() ? group_ : where));
      }
    }
    return params;
  }

 private:
  template <typename Q>
  friend class ParamTable;

  struct Field {
    std::string name;
    std::function<nlohmann::json(const P&)> get;
    std::function<void(P&, const nlohmann::json&)> set;
  };

  static ParamInfo Info(std::string name, ParamType type, std::string unit, std::string doc) {
    ParamInfo info;
    info.name = ToSnake(name);
    info.type = type;
    info.unit = std::move(unit);
    info.doc = std::move(doc);
    return info;
  }

  template <typename E>
  static std::string NameOf(const std::vector<std::pair<E, std::string>>& choices, E value) {
    for (const auto& [v, text] : choices) {
      if (v == value) return text;
    }
    return {};
  }

  void Add(ParamInfo info, std::function<nlohmann::json(const P&)> get,
           std::function<void(P&, const nlohmann::json&)> set) {
    std::vector<ParamInfo> params = schema_.Params();
    fields_.push_back(Field{info.name, std::move(get), std::move(set)});
    params.push_back(std::move(info));
    schema_ = ParamSchema(group_, std::move(params), schema_.Retired());
  }

  std::string group_;
  std::vector<Field> fields_;
  ParamSchema schema_{group_, {}};
};

}  // namespace swan
