#include "liftgym/env/tensor.h"

#include <sstream>

namespace liftgym {

std::size_t ItemSize(DType dtype) {
  switch (dtype) {
    case DType::kInt8:
    case DType::kUInt8:
    case DType::kBool: return 1;
    case DType::kInt16:
    case DType::kUInt16: return 2;
    case DType::kFloat32:
    case DType::kInt32:
    case DType::kUInt32: return 4;
    case DType::kFloat64:
    case DType::kInt64:
    case DType::kUInt64: return 8;
  }
  return 1;
}

std::string_view DTypeName(DType dtype) {
  switch (dtype) {
    case DType::kFloat32: return "float32";
    case DType::kFloat64: return "float64";
    case DType::kInt8: return "int8";
    case DType::kInt16: return "int16";
    case DType::kInt32: return "int32";
    case DType::kInt64: return "int64";
    case DType::kUInt8: return "uint8";
    case DType::kUInt16: return "uint16";
    case DType::kUInt32: return "uint32";
    case DType::kUInt64: return "uint64";
    case DType::kBool: return "bool";
  }
  return "unknown";
}

bool IsFloating(DType dtype) { return dtype == DType::kFloat32 || dtype == DType::kFloat64; }
bool IsInteger(DType dtype) { return !IsFloating(dtype) && dtype != DType::kBool; }

std::int64_t ElementCount(std::span<const std::int64_t> shape) {
  std::int64_t count = 1;
  for (std::int64_t d : shape) count *= d;
  return count;
}

std::string ShapeString(std::span<const std::int64_t> shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(shape[i]);
  }
  return s + "]";
}

namespace {
// Largest tensor we will allocate: guards against shapes whose product overflows.
constexpr std::int64_t kMaxTensorBytes = std::int64_t{1} << 34;

void CheckShape(DType dtype, std::span<const std::int64_t> shape) {
  std::int64_t count = 1;
  for (std::int64_t d : shape) {
    if (d < 0) Fail(ErrorCode::kInvalidArgument, "tensor shape " + ShapeString(shape) +
                                                     " has a negative dimension");
    if (d != 0 && count > kMaxTensorBytes / d) {
      Fail(ErrorCode::kInvalidArgument, "tensor shape " + ShapeString(shape) + " is too large");
    }
    count *= d;
  }
  if (count * static_cast<std::int64_t>(ItemSize(dtype)) > kMaxTensorBytes) {
    Fail(ErrorCode::kInvalidArgument, "tensor shape " + ShapeString(shape) + " is too large");
  }
}
}  // namespace

Tensor::Tensor(DType dtype, std::vector<std::int64_t> shape)
    : dtype_(dtype), shape_(std::move(shape)) {
  CheckShape(dtype_, shape_);
  data_.resize(static_cast<std::size_t>(ElementCount(shape_)) * ItemSize(dtype_));
}

Tensor Tensor::FromBytes(DType dtype, std::vector<std::int64_t> shape, std::string_view bytes) {
  CheckShape(dtype, shape);
  const auto expected = static_cast<std::size_t>(ElementCount(shape)) * ItemSize(dtype);
  if (bytes.size() != expected) {
    Fail(ErrorCode::kInvalidArgument,
         "tensor data has " + std::to_string(bytes.size()) + " bytes but " +
             std::string(DTypeName(dtype)) + ShapeString(shape) + " needs " +
             std::to_string(expected));
  }
  Tensor t(dtype, std::move(shape));
  if (expected) std::memcpy(t.data_.data(), bytes.data(), expected);
  return t;
}

void Tensor::CheckType(DType requested) const {
  if (requested != dtype_) {
    Fail(ErrorCode::kInvalidArgument, "tensor is " + TypeString() + ", not " +
                                          std::string(DTypeName(requested)));
  }
}

double Tensor::AsDouble(std::int64_t i) const {
  const std::byte* p = data_.data() + static_cast<std::size_t>(i) * ItemSize(dtype_);
  auto load = [p](auto tag) {
    decltype(tag) v;
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
  };
  switch (dtype_) {
    case DType::kFloat32: return load(float{});
    case DType::kFloat64: return load(double{});
    case DType::kInt8: return load(std::int8_t{});
    case DType::kInt16: return load(std::int16_t{});
    case DType::kInt32: return load(std::int32_t{});
    case DType::kInt64: return load(std::int64_t{});
    case DType::kUInt8: return load(std::uint8_t{});
    case DType::kUInt16: return load(std::uint16_t{});
    case DType::kUInt32: return load(std::uint32_t{});
    case DType::kUInt64: return load(std::uint64_t{});
    case DType::kBool: return load(std::uint8_t{});
  }
  return 0.0;
}

std::vector<double> Tensor::ToDoubles() const {
  std::vector<double> out(static_cast<std::size_t>(size()));
  for (std::int64_t i = 0; i < size(); ++i) out[static_cast<std::size_t>(i)] = AsDouble(i);
  return out;
}

std::string Tensor::TypeString() const { return std::string(DTypeName(dtype_)) + ShapeString(shape_); }

}  // namespace liftgym
