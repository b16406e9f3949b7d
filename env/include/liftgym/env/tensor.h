#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "liftgym/env/errors.h"

namespace liftgym {

static_assert(std::endian::native == std::endian::little,
              "liftgym packs tensors little-endian and assumes a little-endian host");

/// Element type of a tensor; mirrors liftgym.v1.DType.
enum class DType : std::uint8_t {
  kFloat32,
  kFloat64,
  kInt8,
  kInt16,
  kInt32,
  kInt64,
  kUInt8,
  kUInt16,
  kUInt32,
  kUInt64,
  kBool,  ///< one byte per element, 0 or 1
};

/// Bytes per element.
std::size_t ItemSize(DType dtype);
/// numpy-style name: "float32", "int64", "bool".
std::string_view DTypeName(DType dtype);
bool IsFloating(DType dtype);
bool IsInteger(DType dtype);  ///< signed or unsigned integer (not bool)

template <class T>
constexpr DType DTypeOf();
template <> constexpr DType DTypeOf<float>() { return DType::kFloat32; }
template <> constexpr DType DTypeOf<double>() { return DType::kFloat64; }
template <> constexpr DType DTypeOf<std::int8_t>() { return DType::kInt8; }
template <> constexpr DType DTypeOf<std::int16_t>() { return DType::kInt16; }
template <> constexpr DType DTypeOf<std::int32_t>() { return DType::kInt32; }
template <> constexpr DType DTypeOf<std::int64_t>() { return DType::kInt64; }
template <> constexpr DType DTypeOf<std::uint8_t>() { return DType::kUInt8; }
template <> constexpr DType DTypeOf<std::uint16_t>() { return DType::kUInt16; }
template <> constexpr DType DTypeOf<std::uint32_t>() { return DType::kUInt32; }
template <> constexpr DType DTypeOf<std::uint64_t>() { return DType::kUInt64; }
template <> constexpr DType DTypeOf<bool>() { return DType::kBool; }

/// Number of elements of a shape (1 for a scalar, the empty shape).
std::int64_t ElementCount(std::span<const std::int64_t> shape);
/// "[3, 4]" for messages.
std::string ShapeString(std::span<const std::int64_t> shape);

/// A dense, row-major array of one dtype, stored as packed little-endian bytes (the wire layout,
/// so conversion to and from liftgym.v1.Tensor is a copy).
class Tensor {
 public:
  /// An empty float64 tensor of shape [0].
  Tensor() : dtype_(DType::kFloat64), shape_{0} {}
  /// A zero-filled tensor.
  Tensor(DType dtype, std::vector<std::int64_t> shape);
  /// Adopts raw bytes; throws kInvalidArgument if their count does not fit dtype and shape.
  static Tensor FromBytes(DType dtype, std::vector<std::int64_t> shape, std::string_view bytes);

  template <class T>
  static Tensor FromValues(std::vector<std::int64_t> shape, std::span<const T> values) {
    Tensor t(DTypeOf<T>(), std::move(shape));
    if (static_cast<std::int64_t>(values.size()) != t.size()) {
      Fail(ErrorCode::kInvalidArgument, "tensor of shape " + ShapeString(t.shape_) + " needs " +
                                            std::to_string(t.size()) + " values, got " +
                                            std::to_string(values.size()));
    }
    if (!values.empty()) std::memcpy(t.data_.data(), values.data(), t.data_.size());
    return t;
  }
  template <class T>
  static Tensor FromValues(std::vector<std::int64_t> shape, std::initializer_list<T> values) {
    return FromValues<T>(std::move(shape), std::span<const T>(values.begin(), values.size()));
  }
  /// A 1-D tensor of the given values.
  template <class T>
  static Tensor Vector(std::span<const T> values) {
    return FromValues<T>({static_cast<std::int64_t>(values.size())}, values);
  }
  template <class T>
  static Tensor Scalar(T value) {
    return FromValues<T>({}, std::span<const T>(&value, 1));
  }

  DType dtype() const { return dtype_; }
  const std::vector<std::int64_t>& shape() const { return shape_; }
  std::int64_t size() const { return static_cast<std::int64_t>(data_.size() / ItemSize(dtype_)); }
  std::string_view bytes() const {
    return {reinterpret_cast<const char*>(data_.data()), data_.size()};
  }

  /// Typed element access; throws kInvalidArgument when T does not match the dtype.
  template <class T>
  std::span<const T> values() const {
    CheckType(DTypeOf<T>());
    return {reinterpret_cast<const T*>(data_.data()), static_cast<std::size_t>(size())};
  }
  template <class T>
  std::span<T> mutable_values() {
    CheckType(DTypeOf<T>());
    return {reinterpret_cast<T*>(data_.data()), static_cast<std::size_t>(size())};
  }
  /// Element i converted to double, whatever the dtype.
  double AsDouble(std::int64_t i) const;
  /// All elements converted to double.
  std::vector<double> ToDoubles() const;

  bool operator==(const Tensor& other) const = default;
  /// "float32[2]" for messages.
  std::string TypeString() const;

 private:
  void CheckType(DType requested) const;

  DType dtype_;
  std::vector<std::int64_t> shape_;
  // operator new aligns to at least 16 bytes, so typed spans over it are valid for every dtype
  std::vector<std::byte> data_;
};

}  // namespace liftgym
