#pragma once

#include <cstdint>
#include <string_view>

#include "liftgym/env/env.h"
#include "liftgym/env/errors.h"
#include "liftgym/v1/liftgym.pb.h"

/// Conversion between liftgym.v1 messages and the env layer's types. Every FromProto validates
/// and throws liftgym::Error(kInvalidArgument) naming the field path ("step.action.tensor.data").
namespace liftgym::wire {

inline constexpr std::uint32_t kProtocolMajor = 1;
inline constexpr std::uint32_t kProtocolMinor = 0;

v1::DType ToProto(DType dtype);
DType FromProto(v1::DType dtype, std::string_view path);

void ToProto(const Tensor& tensor, v1::Tensor* out);
Tensor FromProto(const v1::Tensor& tensor, std::string_view path);

void ToProto(const Value& value, v1::Value* out);
Value FromProto(const v1::Value& value, std::string_view path);
/// A dict value to a Dict message (value must be a dict).
void ToProtoDict(const Value& dict, v1::Dict* out);
Value FromProtoDict(const v1::Dict& dict, std::string_view path);

void ToProto(const Space& space, v1::Space* out);
Space FromProto(const v1::Space& space, std::string_view path);

void ToProto(const EnvSpec& spec, v1::EnvSpec* out);
EnvSpec FromProto(const v1::EnvSpec& spec, std::string_view path);

v1::StatusCode ToProto(ErrorCode code);
/// kInternal for codes that do not name an error (UNSPECIFIED, OK).
ErrorCode FromProto(v1::StatusCode code);

}  // namespace liftgym::wire
