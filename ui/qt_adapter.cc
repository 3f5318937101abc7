#include "ui/qt_adapter.h"

#include <QByteArray>
#include <QFile>
#include <QJsonArray>
#include <QJsonObject>
#include <QMetaType>
#include <QVariant>
#include <cmath>
#include <cstdint>
#include <limits>

namespace swan::ui {

QString ToQString(std::string_view text) {
  return QString::fromUtf8(text.data(), static_cast<qsizetype>(text.size()));
}

std::string ToStdString(const QString& text) { return text.toStdString(); }

std::filesystem::path ToPath(const QString& path) {
  return std::filesystem::path(QFile::encodeName(path).toStdString());
}

QString PathToQString(const std::filesystem::path& path) {
  return QFile::decodeName(QByteArray::fromStdString(path.string()));
}

QString ErrorText(const Error& error) { return ToQString(error.message); }

QJsonValue ToQJsonValue(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null:
    case nlohmann::json::value_t::discarded:
      return QJsonValue(QJsonValue::Null);
    case nlohmann::json::value_t::boolean:
      return QJsonValue(value.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return QJsonValue(static_cast<qint64>(value.get<std::int64_t>()));
    case nlohmann::json::value_t::number_unsigned: {
      const auto u = value.get<std::uint64_t>();
      if (u <= static_cast<std::uint64_t>(std::numeric_limits<qint64>::max())) {
        return QJsonValue(static_cast<qint64>(u));
      }
      return QJsonValue(static_cast<double>(u));
    }
    case nlohmann::json::value_t::number_float:
      return QJsonValue(value.get<double>());
    case nlohmann::json::value_t::string:
      return QJsonValue(ToQString(value.get_ref<const std::string&>()));
    case nlohmann::json::value_t::array: {
      QJsonArray array;
      for (const auto& item : value) array.append(ToQJsonValue(item));
      return QJsonValue(array);
    }
    case nlohmann::json::value_t::object:
    case nlohmann::json::value_t::binary: {
      QJsonObject object;
      if (value.is_object()) {
        for (const auto& [key, item] : value.items()) {
          object.insert(ToQString(key), ToQJsonValue(item));
        }
      }
      return QJsonValue(object);
    }
  }
  return QJsonValue(QJsonValue::Null);
}

namespace {

// Qt 6 keeps integers inside QJsonValue as integers; toVariant() tells them from doubles.
bool HoldsInteger(const QJsonValue& value) {
  return value.toVariant().metaType().id() == QMetaType::LongLong;
}

Expected<nlohmann::json> WrongKind(const ParamInfo& info, std::string_view group,
                                   const QJsonValue& value, std::string_view expected) {
  const QString shown = value.isString() ? value.toString() : value.toVariant().toString();
  return MakeError(ErrorCode::kInvalidParams,
                   std::string(group) + "." + info.name + " = " + ToStdString(shown) + " is not " +
                       std::string(expected) + "; allowed: " + info.AllowedText());
}

}  // namespace

Expected<nlohmann::json> FromQJsonValue(const QJsonValue& value, const ParamInfo& info,
                                        std::string_view group) {
  switch (info.type) {
    case ParamType::kBool:
      if (!value.isBool()) return WrongKind(info, group, value, "true or false");
      return nlohmann::json(value.toBool());
    case ParamType::kString:
    case ParamType::kEnum:
      if (!value.isString()) return WrongKind(info, group, value, "text");
      return nlohmann::json(ToStdString(value.toString()));
    case ParamType::kInt: {
      if (!value.isDouble()) return WrongKind(info, group, value, "an integer");
      if (HoldsInteger(value)) return nlohmann::json(static_cast<std::int64_t>(value.toInteger()));
      const double d = value.toDouble();
      // 2^63 is exactly representable; anything at or beyond it does not fit an int64.
      constexpr double kInt64Limit = 9223372036854775808.0;
      if (!std::isfinite(d) || std::trunc(d) != d || d >= kInt64Limit || d < -kInt64Limit) {
        return WrongKind(info, group, value, "an integer");
      }
      return nlohmann::json(static_cast<std::int64_t>(d));
    }
    case ParamType::kDouble:
      if (!value.isDouble()) return WrongKind(info, group, value, "a number");
      return nlohmann::json(HoldsInteger(value) ? static_cast<double>(value.toInteger())
                                                : value.toDouble());
  }
  return WrongKind(info, group, value, "a supported value");
}

}  // namespace swan::ui
