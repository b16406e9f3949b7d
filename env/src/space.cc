#include "liftgym/env/space.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

namespace liftgym {

std::string_view SpaceKindName(Space::Kind kind) {
  switch (kind) {
    case Space::Kind::kBox: return "Box";
    case Space::Kind::kDiscrete: return "Discrete";
    case Space::Kind::kMultiDiscrete: return "MultiDiscrete";
    case Space::Kind::kMultiBinary: return "MultiBinary";
    case Space::Kind::kDict: return "Dict";
  }
  return "unknown";
}

namespace {

std::string Num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

// "[1, 2]" style index of flat element i in a row-major shape; "" for a scalar.
std::string IndexString(std::int64_t flat, const std::vector<std::int64_t>& shape) {
  if (shape.empty()) return "";
  std::vector<std::int64_t> index(shape.size());
  for (std::size_t d = shape.size(); d-- > 0;) {
    index[d] = shape[d] ? flat % shape[d] : 0;
    flat = shape[d] ? flat / shape[d] : 0;
  }
  return ShapeString(index);
}

void CheckShapeValid(const std::vector<std::int64_t>& shape, std::string_view what) {
  for (std::int64_t d : shape) {
    if (d < 0) {
      Fail(ErrorCode::kInvalidArgument,
           std::string(what) + " shape " + ShapeString(shape) + " has a negative dimension");
    }
  }
}

// Bounds of a float32 space are kept at float32 precision, as Gymnasium stores them, so that a
// float32 value on the bound compares equal to it.
double RoundToDType(double x, DType dtype) {
  return dtype == DType::kFloat32 && std::isfinite(x) ? static_cast<double>(static_cast<float>(x))
                                                      : x;
}

std::string CheckTensorType(const Value& value, DType dtype, const std::vector<std::int64_t>& shape,
                            std::string_view path) {
  std::string p(path);
  if (!value.is_tensor()) {
    return p + ": expected a " + std::string(DTypeName(dtype)) + ShapeString(shape) +
           " tensor, got " + KindWithArticle(value.kind());
  }
  const Tensor& t = value.tensor();
  if (t.dtype() != dtype) {
    return p + ": expected dtype " + std::string(DTypeName(dtype)) + ", got " +
           std::string(DTypeName(t.dtype()));
  }
  if (t.shape() != shape) {
    return p + ": expected shape " + ShapeString(shape) + ", got " + ShapeString(t.shape());
  }
  return {};
}

void StoreDouble(Tensor& t, std::int64_t i, double x) {
  auto idx = static_cast<std::size_t>(i);
  switch (t.dtype()) {
    case DType::kFloat32: t.mutable_values<float>()[idx] = static_cast<float>(x); break;
    case DType::kFloat64: t.mutable_values<double>()[idx] = x; break;
    case DType::kInt8: t.mutable_values<std::int8_t>()[idx] = static_cast<std::int8_t>(x); break;
    case DType::kInt16: t.mutable_values<std::int16_t>()[idx] = static_cast<std::int16_t>(x); break;
    case DType::kInt32: t.mutable_values<std::int32_t>()[idx] = static_cast<std::int32_t>(x); break;
    case DType::kInt64: t.mutable_values<std::int64_t>()[idx] = static_cast<std::int64_t>(x); break;
    case DType::kUInt8: t.mutable_values<std::uint8_t>()[idx] = static_cast<std::uint8_t>(x); break;
    case DType::kUInt16:
      t.mutable_values<std::uint16_t>()[idx] = static_cast<std::uint16_t>(x);
      break;
    case DType::kUInt32:
      t.mutable_values<std::uint32_t>()[idx] = static_cast<std::uint32_t>(x);
      break;
    case DType::kUInt64:
      t.mutable_values<std::uint64_t>()[idx] = static_cast<std::uint64_t>(x);
      break;
    case DType::kBool: t.mutable_values<bool>()[idx] = x != 0.0; break;
  }
}

}  // namespace

Space Space::Box(DType dtype, std::vector<std::int64_t> shape, std::vector<double> low,
                 std::vector<double> high) {
  CheckShapeValid(shape, "Box");
  const auto count = static_cast<std::size_t>(ElementCount(shape));
  if (low.size() != count || high.size() != count) {
    Fail(ErrorCode::kInvalidArgument, "Box of shape " + ShapeString(shape) + " needs " +
                                          std::to_string(count) + " bounds, got low " +
                                          std::to_string(low.size()) + " and high " +
                                          std::to_string(high.size()));
  }
  for (std::size_t i = 0; i < count; ++i) {
    if (std::isnan(low[i]) || std::isnan(high[i])) {
      Fail(ErrorCode::kInvalidArgument, "Box bound " + std::to_string(i) + " is NaN");
    }
    if (low[i] > high[i]) {
      Fail(ErrorCode::kInvalidArgument, "Box bound " + std::to_string(i) + ": low " + Num(low[i]) +
                                            " is above high " + Num(high[i]));
    }
    low[i] = RoundToDType(low[i], dtype);
    high[i] = RoundToDType(high[i], dtype);
  }
  Space s;
  s.kind_ = Kind::kBox;
  s.dtype_ = dtype;
  s.shape_ = std::move(shape);
  s.low_ = std::move(low);
  s.high_ = std::move(high);
  return s;
}

Space Space::Box(DType dtype, std::vector<std::int64_t> shape, double low, double high) {
  const auto count = static_cast<std::size_t>(ElementCount(shape));
  return Box(dtype, std::move(shape), std::vector<double>(count, low),
             std::vector<double>(count, high));
}

Space Space::Discrete(std::int64_t n, std::int64_t start) {
  if (n <= 0) Fail(ErrorCode::kInvalidArgument, "Discrete n must be positive, got " + std::to_string(n));
  Space s;
  s.kind_ = Kind::kDiscrete;
  s.dtype_ = DType::kInt64;
  s.n_ = n;
  s.start_ = start;
  return s;
}

Space Space::MultiDiscrete(std::vector<std::int64_t> nvec, std::vector<std::int64_t> start,
                           DType dtype) {
  if (!IsInteger(dtype)) {
    Fail(ErrorCode::kInvalidArgument,
         "MultiDiscrete dtype must be an integer type, got " + std::string(DTypeName(dtype)));
  }
  if (start.empty()) start.assign(nvec.size(), 0);
  if (start.size() != nvec.size()) {
    Fail(ErrorCode::kInvalidArgument, "MultiDiscrete start has " + std::to_string(start.size()) +
                                          " entries for " + std::to_string(nvec.size()) + " axes");
  }
  for (std::size_t i = 0; i < nvec.size(); ++i) {
    if (nvec[i] <= 0) {
      Fail(ErrorCode::kInvalidArgument, "MultiDiscrete nvec[" + std::to_string(i) +
                                            "] must be positive, got " + std::to_string(nvec[i]));
    }
  }
  Space s;
  s.kind_ = Kind::kMultiDiscrete;
  s.dtype_ = dtype;
  s.shape_ = {static_cast<std::int64_t>(nvec.size())};
  s.nvec_ = std::move(nvec);
  s.starts_ = std::move(start);
  return s;
}

Space Space::MultiBinary(std::vector<std::int64_t> shape) {
  CheckShapeValid(shape, "MultiBinary");
  Space s;
  s.kind_ = Kind::kMultiBinary;
  s.dtype_ = DType::kInt8;
  s.shape_ = std::move(shape);
  return s;
}

Space Space::Dict(std::vector<std::pair<std::string, Space>> entries) {
  Space s;
  s.kind_ = Kind::kDict;
  std::set<std::string> seen;
  for (auto& [key, space] : entries) {
    if (key.empty() || !seen.insert(key).second) {
      Fail(ErrorCode::kInvalidArgument, "Dict space key '" + key + "' is empty or repeated");
    }
    s.keys_.push_back(key);
    s.children_.push_back(std::move(space));
  }
  return s;
}

const Space& Space::At(std::string_view key) const {
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    if (keys_[i] == key) return children_[i];
  }
  Fail(ErrorCode::kNotFound, "Dict space has no key '" + std::string(key) + "'");
}

std::string Space::Check(const Value& value, std::string_view path) const {
  const std::string p(path);
  switch (kind_) {
    case Kind::kBox: {
      if (auto e = CheckTensorType(value, dtype_, shape_, path); !e.empty()) return e;
      const Tensor& t = value.tensor();
      for (std::int64_t i = 0; i < t.size(); ++i) {
        const double x = t.AsDouble(i);
        const auto k = static_cast<std::size_t>(i);
        const std::string where = p + IndexString(i, shape_);
        if (std::isnan(x)) return where + " is NaN";
        if (std::isinf(x)) return where + " = " + Num(x) + " is not finite";
        if (x < low_[k]) return where + " = " + Num(x) + " is below the lower bound " + Num(low_[k]);
        if (x > high_[k]) return where + " = " + Num(x) + " is above the upper bound " + Num(high_[k]);
      }
      return {};
    }
    case Kind::kDiscrete: {
      std::int64_t x = 0;
      if (value.kind() == Value::Kind::kInteger) {
        x = value.integer();
      } else if (value.is_tensor() && value.tensor().shape().empty() &&
                 IsInteger(value.tensor().dtype())) {
        x = static_cast<std::int64_t>(value.tensor().AsDouble(0));
      } else {
        return p + ": expected an integer for Discrete(" + std::to_string(n_) + "), got " +
               (value.is_tensor() ? "a " + value.tensor().TypeString() + " tensor"
                                  : KindWithArticle(value.kind()));
      }
      if (x < start_ || x >= start_ + n_) {
        return p + " = " + std::to_string(x) + " is outside Discrete values " +
               std::to_string(start_) + ".." + std::to_string(start_ + n_ - 1);
      }
      return {};
    }
    case Kind::kMultiDiscrete: {
      if (auto e = CheckTensorType(value, dtype_, shape_, path); !e.empty()) return e;
      const Tensor& t = value.tensor();
      for (std::size_t i = 0; i < nvec_.size(); ++i) {
        const double x = t.AsDouble(static_cast<std::int64_t>(i));
        const auto lo = static_cast<double>(starts_[i]);
        const auto hi = static_cast<double>(starts_[i] + nvec_[i] - 1);
        if (x < lo || x > hi) {
          return p + "[" + std::to_string(i) + "] = " + Num(x) + " is outside " + Num(lo) + ".." +
                 Num(hi);
        }
      }
      return {};
    }
    case Kind::kMultiBinary: {
      if (auto e = CheckTensorType(value, dtype_, shape_, path); !e.empty()) return e;
      const Tensor& t = value.tensor();
      for (std::int64_t i = 0; i < t.size(); ++i) {
        const double x = t.AsDouble(i);
        if (x != 0.0 && x != 1.0) return p + IndexString(i, shape_) + " = " + Num(x) + " is not 0 or 1";
      }
      return {};
    }
    case Kind::kDict: {
      if (!value.is_dict()) {
        return p + ": expected a dict, got " + KindWithArticle(value.kind());
      }
      for (const auto& key : value.keys()) {
        if (std::find(keys_.begin(), keys_.end(), key) == keys_.end()) {
          return p + ": unknown key '" + key + "'";
        }
      }
      for (std::size_t i = 0; i < keys_.size(); ++i) {
        const Value* child = value.Find(keys_[i]);
        if (!child) return p + ": missing key '" + keys_[i] + "'";
        if (auto e = children_[i].Check(*child, p + "." + keys_[i]); !e.empty()) return e;
      }
      return {};
    }
  }
  return p + ": unknown space kind";
}

Value Space::Sample(Rng& rng) const {
  switch (kind_) {
    case Kind::kBox: {
      Tensor t(dtype_, shape_);
      for (std::int64_t i = 0; i < t.size(); ++i) {
        const auto k = static_cast<std::size_t>(i);
        const double lo = low_[k], hi = high_[k];
        double x;
        if (IsFloating(dtype_)) {
          const bool lo_inf = std::isinf(lo), hi_inf = std::isinf(hi);
          if (!lo_inf && !hi_inf) {
            x = std::min(rng.Uniform(lo, hi), hi);
          } else if (lo_inf && hi_inf) {
            x = rng.Normal(0.0, 1.0);
          } else {
            const double e = -std::log(1.0 - rng.Uniform01());  // exponential(1)
            x = lo_inf ? hi - e : lo + e;
          }
        } else {
          const double big = 1e15;  // integer boxes with infinite bounds sample a finite range
          const auto ilo = static_cast<std::int64_t>(std::ceil(std::max(lo, -big)));
          const auto ihi = static_cast<std::int64_t>(std::floor(std::min(hi, big)));
          x = static_cast<double>(rng.UniformInt(ilo, ihi));
        }
        StoreDouble(t, i, x);
      }
      return Value::Of(std::move(t));
    }
    case Kind::kDiscrete:
      return Value::Integer(rng.UniformInt(start_, start_ + n_ - 1));
    case Kind::kMultiDiscrete: {
      Tensor t(dtype_, shape_);
      for (std::size_t i = 0; i < nvec_.size(); ++i) {
        StoreDouble(t, static_cast<std::int64_t>(i),
                    static_cast<double>(rng.UniformInt(starts_[i], starts_[i] + nvec_[i] - 1)));
      }
      return Value::Of(std::move(t));
    }
    case Kind::kMultiBinary: {
      Tensor t(dtype_, shape_);
      for (std::int64_t i = 0; i < t.size(); ++i) {
        StoreDouble(t, i, static_cast<double>(rng.UniformInt(0, 1)));
      }
      return Value::Of(std::move(t));
    }
    case Kind::kDict: {
      Value v = Value::Dict();
      for (std::size_t i = 0; i < keys_.size(); ++i) v.Set(keys_[i], children_[i].Sample(rng));
      return v;
    }
  }
  return {};
}

std::string Space::DebugString() const {
  auto list = [](const auto& xs) {
    std::string s = "[";
    for (std::size_t i = 0; i < xs.size(); ++i) {
      if (i) s += ", ";
      s += Num(static_cast<double>(xs[i]));
    }
    return s + "]";
  };
  switch (kind_) {
    case Kind::kBox:
      return "Box(" + std::string(DTypeName(dtype_)) + ", " + ShapeString(shape_) +
             ", low=" + list(low_) + ", high=" + list(high_) + ")";
    case Kind::kDiscrete:
      return "Discrete(" + std::to_string(n_) + ", start=" + std::to_string(start_) + ")";
    case Kind::kMultiDiscrete:
      return "MultiDiscrete(" + list(nvec_) + ", start=" + list(starts_) + ")";
    case Kind::kMultiBinary:
      return "MultiBinary(" + ShapeString(shape_) + ")";
    case Kind::kDict: {
      std::string s = "Dict(";
      for (std::size_t i = 0; i < keys_.size(); ++i) {
        if (i) s += ", ";
        s += keys_[i] + ": " + children_[i].DebugString();
      }
      return s + ")";
    }
  }
  return "?";
}

}  // namespace liftgym
