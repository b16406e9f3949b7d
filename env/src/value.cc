#include "liftgym/env/value.h"

#include <cstdio>

namespace liftgym {

std::string_view KindName(Value::Kind kind) {
  switch (kind) {
    case Value::Kind::kNone: return "none";
    case Value::Kind::kTensor: return "tensor";
    case Value::Kind::kNumber: return "number";
    case Value::Kind::kInteger: return "integer";
    case Value::Kind::kFlag: return "flag";
    case Value::Kind::kText: return "text";
    case Value::Kind::kDict: return "dict";
  }
  return "unknown";
}

std::string KindWithArticle(Value::Kind kind) {
  const std::string_view name = KindName(kind);
  const bool vowel = std::string_view("aeiou").find(name.front()) != std::string_view::npos;
  return std::string(vowel ? "an " : "a ") + std::string(name);
}

Value Value::Of(Tensor tensor) {
  Value v;
  v.kind_ = Kind::kTensor;
  v.tensor_ = std::move(tensor);
  return v;
}
Value Value::Number(double x) {
  Value v;
  v.kind_ = Kind::kNumber;
  v.number_ = x;
  return v;
}
Value Value::Integer(std::int64_t x) {
  Value v;
  v.kind_ = Kind::kInteger;
  v.integer_ = x;
  return v;
}
Value Value::Flag(bool x) {
  Value v;
  v.kind_ = Kind::kFlag;
  v.flag_ = x;
  return v;
}
Value Value::Text(std::string x) {
  Value v;
  v.kind_ = Kind::kText;
  v.text_ = std::move(x);
  return v;
}
Value Value::Dict() {
  Value v;
  v.kind_ = Kind::kDict;
  return v;
}

void Value::RequireKind(Kind expected) const {
  if (kind_ != expected) {
    Fail(ErrorCode::kInvalidArgument, "expected " + KindWithArticle(expected) + " value, got " +
                                          KindWithArticle(kind_));
  }
}

const Tensor& Value::tensor() const {
  RequireKind(Kind::kTensor);
  return tensor_;
}
Tensor& Value::mutable_tensor() {
  RequireKind(Kind::kTensor);
  return tensor_;
}
double Value::number() const {
  if (kind_ == Kind::kInteger) return static_cast<double>(integer_);
  RequireKind(Kind::kNumber);
  return number_;
}
std::int64_t Value::integer() const {
  RequireKind(Kind::kInteger);
  return integer_;
}
bool Value::flag() const {
  RequireKind(Kind::kFlag);
  return flag_;
}
const std::string& Value::text() const {
  RequireKind(Kind::kText);
  return text_;
}

Value& Value::Set(std::string_view key, Value value) {
  RequireKind(Kind::kDict);
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    if (keys_[i] == key) {
      children_[i] = std::move(value);
      return *this;
    }
  }
  keys_.emplace_back(key);
  children_.push_back(std::move(value));
  return *this;
}

const Value* Value::Find(std::string_view key) const {
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    if (keys_[i] == key) return &children_[i];
  }
  return nullptr;
}

const Value& Value::At(std::string_view key) const {
  RequireKind(Kind::kDict);
  const Value* v = Find(key);
  if (!v) Fail(ErrorCode::kInvalidArgument, "missing key '" + std::string(key) + "'");
  return *v;
}

std::string Value::DebugString() const {
  char buf[64];
  switch (kind_) {
    case Kind::kNone: return "none";
    case Kind::kNumber:
      std::snprintf(buf, sizeof buf, "%.6g", number_);
      return buf;
    case Kind::kInteger: return std::to_string(integer_);
    case Kind::kFlag: return flag_ ? "true" : "false";
    case Kind::kText: return "\"" + text_ + "\"";
    case Kind::kTensor: {
      std::string s = tensor_.TypeString();
      if (tensor_.size() <= 8) {
        s += "{";
        for (std::int64_t i = 0; i < tensor_.size(); ++i) {
          std::snprintf(buf, sizeof buf, "%s%.4g", i ? ", " : "", tensor_.AsDouble(i));
          s += buf;
        }
        s += "}";
      }
      return s;
    }
    case Kind::kDict: {
      std::string s = "{";
      for (std::size_t i = 0; i < keys_.size(); ++i) {
        if (i) s += ", ";
        s += keys_[i] + ": " + children_[i].DebugString();
      }
      return s + "}";
    }
  }
  return "?";
}

}  // namespace liftgym
