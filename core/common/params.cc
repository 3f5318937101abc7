#include "core/common/params.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

namespace swan {
namespace {

std::string FormatNumber(double v) {
  if (std::isfinite(v) && v == std::trunc(v) && std::fabs(v) < 1e18) {
    return std::to_string(static_cast<long long>(v));
  }
  std::ostringstream out;
  out << v;
  return out.str();
}

// Levenshtein distance, for "did you mean" suggestions on unknown keys.
std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string Describe(const nlohmann::json& value) {
  std::string text = value.dump();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

}  // namespace

std::string_view ParamTypeName(ParamType type) {
  switch (type) {
    case ParamType::kBool:
      return "bool";
    case ParamType::kInt:
      return "int";
    case ParamType::kDouble:
      return "number";
    case ParamType::kString:
      return "string";
    case ParamType::kEnum:
      return "choice";
  }
  return "number";
}

std::string ToKebab(std::string_view name) {
  std::string out(name);
  std::replace(out.begin(), out.end(), '_', '-');
  return out;
}

std::string ToSnake(std::string_view name) {
  std::string out(name);
  std::replace(out.begin(), out.end(), '-', '_');
  return out;
}

std::string ParamInfo::CliName() const { return ToKebab(name); }

std::string ParamInfo::AllowedText() const {
  switch (type) {
    case ParamType::kBool:
      return "true or false";
    case ParamType::kString:
      return "any text";
    case ParamType::kEnum: {
      std::string out = "one of: ";
      for (std::size_t i = 0; i < choices.size(); ++i) out += (i ? ", " : "") + choices[i];
      return out;
    }
    case ParamType::kInt:
    case ParamType::kDouble: {
      std::string out = "[" + FormatNumber(min.value_or(-INFINITY)) + ", " +
                        FormatNumber(max.value_or(INFINITY)) + "]";
      if (type == ParamType::kInt) out = "an integer in " + out;
      if (!unit.empty()) out += " " + unit;
      return out;
    }
  }
  return {};
}

const ParamInfo* ParamSchema::Find(std::string_view name) const {
  const std::string snake = ToSnake(name);
  for (const auto& p : params_) {
    if (p.name == snake) return &p;
  }
  return nullptr;
}

const RetiredParam* ParamSchema::FindRetired(std::string_view name) const {
  const std::string snake = ToSnake(name);
  for (const auto& r : retired_) {
    if (r.name == snake) return &r;
  }
  return nullptr;
}

nlohmann::json ParamSchema::Defaults() const {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& p : params_) out[p.name] = p.default_value;
  return out;
}

Expected<void> ParamSchema::CheckValue(const ParamInfo& info, const nlohmann::json& value,
                                       std::string_view where) const {
  const std::string field = std::string(where) + "." + info.name;
  auto fail = [&](const std::string& why) -> Expected<void> {
    return MakeError(ErrorCode::kInvalidParams, field + " = " + Describe(value) + " " + why +
                                                    "; allowed: " + info.AllowedText());
  };
  switch (info.type) {
    case ParamType::kBool:
      if (!value.is_boolean()) return fail("is not a boolean");
      return {};
    case ParamType::kString:
      if (!value.is_string()) return fail("is not a string");
      return {};
    case ParamType::kEnum: {
      if (!value.is_string()) return fail("is not a string");
      const auto& s = value.get_ref<const std::string&>();
      if (std::find(info.choices.begin(), info.choices.end(), s) == info.choices.end()) {
        return fail("is not a known choice");
      }
      return {};
    }
    case ParamType::kInt:
    case ParamType::kDouble: {
      if (!value.is_number()) return fail("is not a number");
      if (info.type == ParamType::kInt && !value.is_number_integer()) {
        return fail("is not an integer");
      }
      const double v = value.get<double>();
      if (!std::isfinite(v)) return fail("is not a finite number");
      if ((info.min && v < *info.min) || (info.max && v > *info.max)) {
        return fail("is out of range");
      }
      return {};
    }
  }
  return {};
}

Expected<nlohmann::json> ParamSchema::Normalize(const nlohmann::json& values,
                                                std::string_view where) const {
  if (values.is_null()) return Defaults();
  if (!values.is_object()) {
    return MakeError(ErrorCode::kInvalidParams, std::string(where) + " must be a JSON object of " +
                                                    "parameters, not " + Describe(values));
  }
  nlohmann::json out = Defaults();
  for (const auto& [key, value] : values.items()) {
    const ParamInfo* info = Find(key);
    if (!info && FindRetired(key)) continue;
    if (!info) {
      std::string message = std::string(where) + " has an unknown parameter '" + key + "'";
      const ParamInfo* best = nullptr;
      std::size_t best_distance = 4;
      for (const auto& p : params_) {
        const std::size_t d = EditDistance(ToSnake(key), p.name);
        if (d < best_distance) best = &p, best_distance = d;
      }
      if (best) message += " (did you mean '" + best->name + "'?)";
      message += "; known parameters: ";
      for (std::size_t i = 0; i < params_.size(); ++i) message += (i ? ", " : "") + params_[i].name;
      if (params_.empty()) message += "none";
      return MakeError(ErrorCode::kInvalidParams, message);
    }
    if (auto ok = CheckValue(*info, value, where); !ok) return tl::unexpected<Error>(ok.error());
    out[info->name] = value;
  }
  return out;
}

Expected<nlohmann::json> ParamSchema::ParseText(std::string_view name,
                                                std::string_view text) const {
  const ParamInfo* info = Find(name);
  if (const RetiredParam* retired = info ? nullptr : FindRetired(name)) {
    return MakeError(ErrorCode::kInvalidParams, "--" + group_ + "." + ToKebab(retired->name) +
                                                    " no longer exists: " + retired->note);
  }
  if (!info) {
    // Let Normalize produce the unknown-key message with suggestions.
    auto unknown = Normalize(nlohmann::json{{std::string(name), nullptr}}, "--" + group_);
    return tl::unexpected<Error>(unknown.error());
  }
  const std::string flag = "--" + group_ + "." + info->CliName();
  auto fail = [&](const std::string& why) -> Expected<nlohmann::json> {
    return MakeError(ErrorCode::kInvalidParams, flag + "=" + std::string(text) + " " + why +
                                                    "; allowed: " + info->AllowedText());
  };
  switch (info->type) {
    case ParamType::kBool:
      if (text == "true" || text == "1" || text == "on" || text == "yes") return true;
      if (text == "false" || text == "0" || text == "off" || text == "no") return false;
      return fail("is not a boolean");
    case ParamType::kString:
    case ParamType::kEnum:
      return nlohmann::json(std::string(text));
    case ParamType::kInt: {
      long long v = 0;
      const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
      if (ec != std::errc() || ptr != text.data() + text.size()) return fail("is not an integer");
      return nlohmann::json(v);
    }
    case ParamType::kDouble: {
      double v = 0;
      const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
      if (ec != std::errc() || ptr != text.data() + text.size()) return fail("is not a number");
      if (!std::isfinite(v)) return fail("is not a finite number");
      return nlohmann::json(v);
    }
  }
  return fail("cannot be parsed");
}

}  // namespace swan
