#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "liftgym/env/value.h"

namespace liftgym {

/// Fills `given` into a copy of `defaults` (both dicts). Every given key must exist in defaults
/// and have a compatible kind: an integer is accepted where a number is expected, and a tensor
/// must match the default's dtype and shape. Otherwise throws kInvalidArgument naming `context`
/// ("BlockPush-v0 option"), the key, the expected and the given kind.
Value MergeOptions(const Value& defaults, const Value& given, std::string_view context);

/// Typed reads from a merged options dict, for env constructors.
double OptionNumber(const Value& options, std::string_view key);
std::int64_t OptionInteger(const Value& options, std::string_view key);
bool OptionFlag(const Value& options, std::string_view key);
const std::string& OptionText(const Value& options, std::string_view key);

/// Throws kInvalidArgument "<context> '<key>' = <value> must be in [low, high]" when outside.
void RequireInRange(std::string_view context, std::string_view key, double value, double low,
                    double high);

}  // namespace liftgym
