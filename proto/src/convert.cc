#include "liftgym/wire/convert.h"

#include <set>
#include <string>

namespace liftgym::wire {

namespace {
[[noreturn]] void Bad(std::string_view path, const std::string& what) {
  Fail(ErrorCode::kInvalidArgument, std::string(path) + ": " + what);
}
std::string Join(std::string_view a, std::string_view b) { return std::string(a) + "." + std::string(b); }
}  // namespace

v1::DType ToProto(DType dtype) {
  switch (dtype) {
    case DType::kFloat32: return v1::FLOAT32;
    case DType::kFloat64: return v1::FLOAT64;
    case DType::kInt8: return v1::INT8;
    case DType::kInt16: return v1::INT16;
    case DType::kInt32: return v1::INT32;
    case DType::kInt64: return v1::INT64;
    case DType::kUInt8: return v1::UINT8;
    case DType::kUInt16: return v1::UINT16;
    case DType::kUInt32: return v1::UINT32;
    case DType::kUInt64: return v1::UINT64;
    case DType::kBool: return v1::BOOL;
  }
  return v1::DTYPE_UNSPECIFIED;
}

DType FromProto(v1::DType dtype, std::string_view path) {
  switch (dtype) {
    case v1::FLOAT32: return DType::kFloat32;
    case v1::FLOAT64: return DType::kFloat64;
    case v1::INT8: return DType::kInt8;
    case v1::INT16: return DType::kInt16;
    case v1::INT32: return DType::kInt32;
    case v1::INT64: return DType::kInt64;
    case v1::UINT8: return DType::kUInt8;
    case v1::UINT16: return DType::kUInt16;
    case v1::UINT32: return DType::kUInt32;
    case v1::UINT64: return DType::kUInt64;
    case v1::BOOL: return DType::kBool;
    default: Bad(path, "dtype " + std::to_string(static_cast<int>(dtype)) + " is not a valid dtype");
  }
}

void ToProto(const Tensor& tensor, v1::Tensor* out) {
  out->set_dtype(ToProto(tensor.dtype()));
  out->mutable_shape()->Assign(tensor.shape().begin(), tensor.shape().end());
  out->set_data(tensor.bytes().data(), tensor.bytes().size());
}

Tensor FromProto(const v1::Tensor& tensor, std::string_view path) {
  const DType dtype = FromProto(tensor.dtype(), Join(path, "dtype"));
  std::vector<std::int64_t> shape(tensor.shape().begin(), tensor.shape().end());
  try {
    return Tensor::FromBytes(dtype, std::move(shape), tensor.data());
  } catch (const Error& e) {
    Bad(path, e.what());
  }
}

void ToProto(const Value& value, v1::Value* out) {
  switch (value.kind()) {
    case Value::Kind::kNone: out->Clear(); break;
    case Value::Kind::kTensor: ToProto(value.tensor(), out->mutable_tensor()); break;
    case Value::Kind::kNumber: out->set_number(value.number()); break;
    case Value::Kind::kInteger: out->set_integer(value.integer()); break;
    case Value::Kind::kFlag: out->set_flag(value.flag()); break;
    case Value::Kind::kText: out->set_text(value.text()); break;
    case Value::Kind::kDict: ToProtoDict(value, out->mutable_dict()); break;
  }
}

Value FromProto(const v1::Value& value, std::string_view path) {
  switch (value.kind_case()) {
    case v1::Value::kTensor: return Value::Of(FromProto(value.tensor(), Join(path, "tensor")));
    case v1::Value::kDict: return FromProtoDict(value.dict(), Join(path, "dict"));
    case v1::Value::kNumber: return Value::Number(value.number());
    case v1::Value::kInteger: return Value::Integer(value.integer());
    case v1::Value::kFlag: return Value::Flag(value.flag());
    case v1::Value::kText: return Value::Text(value.text());
    case v1::Value::KIND_NOT_SET: return Value();
  }
  return Value();
}

void ToProtoDict(const Value& dict, v1::Dict* out) {
  out->Clear();
  if (dict.is_none()) return;
  if (!dict.is_dict()) Fail(ErrorCode::kInternal, "ToProtoDict of a " + std::string(KindName(dict.kind())));
  for (std::size_t i = 0; i < dict.size(); ++i) {
    out->add_keys(dict.keys()[i]);
    ToProto(dict.values()[i], out->add_values());
  }
}

Value FromProtoDict(const v1::Dict& dict, std::string_view path) {
  if (dict.keys_size() != dict.values_size()) {
    Bad(path, "has " + std::to_string(dict.keys_size()) + " keys but " +
                  std::to_string(dict.values_size()) + " values");
  }
  Value out = Value::Dict();
  std::set<std::string_view> seen;
  for (int i = 0; i < dict.keys_size(); ++i) {
    const std::string& key = dict.keys(i);
    if (!seen.insert(key).second) Bad(path, "key '" + key + "' appears twice");
    out.Set(key, FromProto(dict.values(i), Join(path, key)));
  }
  return out;
}

void ToProto(const Space& space, v1::Space* out) {
  switch (space.kind()) {
    case Space::Kind::kBox: {
      v1::BoxSpace* box = out->mutable_box();
      box->set_dtype(ToProto(space.dtype()));
      box->mutable_shape()->Assign(space.shape().begin(), space.shape().end());
      box->mutable_low()->Assign(space.low().begin(), space.low().end());
      box->mutable_high()->Assign(space.high().begin(), space.high().end());
      break;
    }
    case Space::Kind::kDiscrete:
      out->mutable_discrete()->set_n(space.n());
      out->mutable_discrete()->set_start(space.start());
      break;
    case Space::Kind::kMultiDiscrete: {
      v1::MultiDiscreteSpace* md = out->mutable_multi_discrete();
      md->set_dtype(ToProto(space.dtype()));
      md->mutable_nvec()->Assign(space.nvec().begin(), space.nvec().end());
      md->mutable_start()->Assign(space.starts().begin(), space.starts().end());
      break;
    }
    case Space::Kind::kMultiBinary:
      out->mutable_multi_binary()->mutable_shape()->Assign(space.shape().begin(), space.shape().end());
      break;
    case Space::Kind::kDict: {
      v1::DictSpace* d = out->mutable_dict();
      for (std::size_t i = 0; i < space.keys().size(); ++i) {
        d->add_keys(space.keys()[i]);
        ToProto(space.subspaces()[i], d->add_spaces());
      }
      break;
    }
  }
}

Space FromProto(const v1::Space& space, std::string_view path) {
  try {
    switch (space.kind_case()) {
      case v1::Space::kBox: {
        const auto& b = space.box();
        return Space::Box(FromProto(b.dtype(), Join(path, "box.dtype")),
                          {b.shape().begin(), b.shape().end()}, {b.low().begin(), b.low().end()},
                          {b.high().begin(), b.high().end()});
      }
      case v1::Space::kDiscrete:
        return Space::Discrete(space.discrete().n(), space.discrete().start());
      case v1::Space::kMultiDiscrete: {
        const auto& m = space.multi_discrete();
        return Space::MultiDiscrete({m.nvec().begin(), m.nvec().end()},
                                    {m.start().begin(), m.start().end()},
                                    FromProto(m.dtype(), Join(path, "multi_discrete.dtype")));
      }
      case v1::Space::kMultiBinary:
        return Space::MultiBinary({space.multi_binary().shape().begin(),
                                   space.multi_binary().shape().end()});
      case v1::Space::kDict: {
        const auto& d = space.dict();
        if (d.keys_size() != d.spaces_size()) Bad(path, "dict keys and spaces differ in count");
        std::vector<std::pair<std::string, Space>> entries;
        for (int i = 0; i < d.keys_size(); ++i) {
          entries.emplace_back(d.keys(i), FromProto(d.spaces(i), Join(path, d.keys(i))));
        }
        return Space::Dict(std::move(entries));
      }
      case v1::Space::KIND_NOT_SET: break;
    }
  } catch (const Error& e) {
    if (std::string_view(e.what()).starts_with(path)) throw;
    Bad(path, e.what());
  }
  Bad(path, "space has no kind");
}

void ToProto(const EnvSpec& spec, v1::EnvSpec* out) {
  out->set_env_id(spec.env_id);
  out->set_description(spec.description);
  ToProto(spec.observation_space, out->mutable_observation_space());
  ToProto(spec.action_space, out->mutable_action_space());
  out->set_max_episode_steps(spec.max_episode_steps);
  out->set_control_period_s(spec.control_period_s);
  out->set_physics_substeps(spec.physics_substeps);
  for (const auto& m : spec.render_modes) out->add_render_modes(m);
  out->set_reward_min(spec.reward_min);
  out->set_reward_max(spec.reward_max);
  ToProtoDict(spec.metadata, out->mutable_metadata());
  ToProtoDict(spec.options, out->mutable_options());
}

EnvSpec FromProto(const v1::EnvSpec& spec, std::string_view path) {
  EnvSpec out;
  out.env_id = spec.env_id();
  out.description = spec.description();
  out.observation_space = FromProto(spec.observation_space(), Join(path, "observation_space"));
  out.action_space = FromProto(spec.action_space(), Join(path, "action_space"));
  out.max_episode_steps = spec.max_episode_steps();
  out.control_period_s = spec.control_period_s();
  out.physics_substeps = spec.physics_substeps();
  out.render_modes.assign(spec.render_modes().begin(), spec.render_modes().end());
  out.reward_min = spec.reward_min();
  out.reward_max = spec.reward_max();
  out.metadata = FromProtoDict(spec.metadata(), Join(path, "metadata"));
  out.options = FromProtoDict(spec.options(), Join(path, "options"));
  return out;
}

v1::StatusCode ToProto(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument: return v1::INVALID_ARGUMENT;
    case ErrorCode::kNotFound: return v1::NOT_FOUND;
    case ErrorCode::kFailedPrecondition: return v1::FAILED_PRECONDITION;
    case ErrorCode::kResourceExhausted: return v1::RESOURCE_EXHAUSTED;
    case ErrorCode::kUnavailable: return v1::UNAVAILABLE;
    case ErrorCode::kAborted: return v1::ABORTED;
    case ErrorCode::kDeadlineExceeded: return v1::DEADLINE_EXCEEDED;
    case ErrorCode::kVersionMismatch: return v1::VERSION_MISMATCH;
    case ErrorCode::kUnimplemented: return v1::UNIMPLEMENTED;
    case ErrorCode::kInternal: return v1::INTERNAL;
  }
  return v1::INTERNAL;
}

ErrorCode FromProto(v1::StatusCode code) {
  switch (code) {
    case v1::INVALID_ARGUMENT: return ErrorCode::kInvalidArgument;
    case v1::NOT_FOUND: return ErrorCode::kNotFound;
    case v1::FAILED_PRECONDITION: return ErrorCode::kFailedPrecondition;
    case v1::VERSION_MISMATCH: return ErrorCode::kVersionMismatch;
    case v1::RESOURCE_EXHAUSTED: return ErrorCode::kResourceExhausted;
    case v1::UNAVAILABLE: return ErrorCode::kUnavailable;
    case v1::ABORTED: return ErrorCode::kAborted;
    case v1::DEADLINE_EXCEEDED: return ErrorCode::kDeadlineExceeded;
    case v1::UNIMPLEMENTED: return ErrorCode::kUnimplemented;
    default: return ErrorCode::kInternal;
  }
}

}  // namespace liftgym::wire
