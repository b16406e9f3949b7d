#include "liftgym/env/options.h"

#include <cmath>
#include <cstdio>

namespace liftgym {

namespace {
std::string KnownKeys(const Value& defaults) {
  std::string s;
  for (const auto& k : defaults.keys()) s += (s.empty() ? "" : ", ") + k;
  return s.empty() ? "(none)" : s;
}

std::string Describe(const Value& v) {
  return v.is_tensor() ? "a " + v.tensor().TypeString() + " tensor" : KindWithArticle(v.kind());
}
}  // namespace

Value MergeOptions(const Value& defaults, const Value& given, std::string_view context) {
  const std::string ctx(context);
  if (given.is_none()) return defaults;
  if (!given.is_dict()) {
    Fail(ErrorCode::kInvalidArgument, ctx + "s must be a dict, got " + Describe(given));
  }
  Value merged = defaults;
  for (std::size_t i = 0; i < given.size(); ++i) {
    const std::string& key = given.keys()[i];
    const Value& value = given.values()[i];
    const Value* expected = defaults.Find(key);
    if (!expected) {
      Fail(ErrorCode::kInvalidArgument,
           ctx + " '" + key + "' is unknown; known: " + KnownKeys(defaults));
    }
    bool ok = value.kind() == expected->kind();
    Value converted = value;
    if (expected->kind() == Value::Kind::kNumber && value.kind() == Value::Kind::kInteger) {
      ok = true;
      converted = Value::Number(static_cast<double>(value.integer()));
    }
    if (ok && expected->is_tensor() &&
        (value.tensor().dtype() != expected->tensor().dtype() ||
         value.tensor().shape() != expected->tensor().shape())) {
      ok = false;
    }
    // A dict default with entries fixes the keys it accepts; an empty one takes any dict (an
    // inline description the env validates itself).
    if (ok && expected->is_dict() && expected->size() > 0) {
      converted = MergeOptions(*expected, value, ctx + " '" + key + "' field");
    }
    if (!ok) {
      Fail(ErrorCode::kInvalidArgument, ctx + " '" + key + "' must be " + Describe(*expected) +
                                            ", got " + Describe(value));
    }
    if (converted.kind() == Value::Kind::kNumber && !std::isfinite(converted.number())) {
      Fail(ErrorCode::kInvalidArgument, ctx + " '" + key + "' must be finite, got " +
                                            converted.DebugString());
    }
    merged.Set(key, std::move(converted));
  }
  return merged;
}

double OptionNumber(const Value& options, std::string_view key) { return options.At(key).number(); }
std::int64_t OptionInteger(const Value& options, std::string_view key) {
  return options.At(key).integer();
}
bool OptionFlag(const Value& options, std::string_view key) { return options.At(key).flag(); }
const std::string& OptionText(const Value& options, std::string_view key) {
  return options.At(key).text();
}

void RequireInRange(std::string_view context, std::string_view key, double value, double low,
                    double high) {
  if (!(value >= low && value <= high)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, " = %.9g must be in [%.9g, %.9g]", value, low, high);
    Fail(ErrorCode::kInvalidArgument,
         std::string(context) + " '" + std::string(key) + "'" + buf);
  }
}

}  // namespace liftgym
