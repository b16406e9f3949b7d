#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "liftgym/env/tensor.h"

namespace liftgym {

/// An observation, action, option or info entry: a tensor, a number, an integer, a flag, a text,
/// or an ordered dict of named values. Mirrors liftgym.v1.Value.
class Value {
 public:
  enum class Kind { kNone, kTensor, kNumber, kInteger, kFlag, kText, kDict };

  Value() = default;
  static Value Of(Tensor tensor);
  static Value Number(double x);
  static Value Integer(std::int64_t x);
  static Value Flag(bool x);
  static Value Text(std::string x);
  /// An empty dict.
  static Value Dict();

  Kind kind() const { return kind_; }
  bool is_none() const { return kind_ == Kind::kNone; }
  bool is_dict() const { return kind_ == Kind::kDict; }
  bool is_tensor() const { return kind_ == Kind::kTensor; }

  /// Typed access; each throws kInvalidArgument naming the actual kind when it does not match.
  const Tensor& tensor() const;
  Tensor& mutable_tensor();
  double number() const;  ///< also accepts an integer
  std::int64_t integer() const;
  bool flag() const;
  const std::string& text() const;

  // Dict access. Keys keep their insertion order.
  const std::vector<std::string>& keys() const { return keys_; }
  const std::vector<Value>& values() const { return children_; }
  std::size_t size() const { return children_.size(); }
  /// Sets key to value, replacing an existing entry in place; the value must be a dict.
  Value& Set(std::string_view key, Value value);
  /// The entry for key, or nullptr.
  const Value* Find(std::string_view key) const;
  /// The entry for key; throws kInvalidArgument naming the key when absent.
  const Value& At(std::string_view key) const;
  bool Contains(std::string_view key) const { return Find(key) != nullptr; }

  bool operator==(const Value& other) const = default;

  /// Short human-readable form for logs and messages.
  std::string DebugString() const;

 private:
  void RequireKind(Kind expected) const;

  Kind kind_ = Kind::kNone;
  Tensor tensor_;
  double number_ = 0.0;
  std::int64_t integer_ = 0;
  bool flag_ = false;
  std::string text_;
  std::vector<std::string> keys_;
  std::vector<Value> children_;
};

std::string_view KindName(Value::Kind kind);
/// "an integer", "a tensor": the kind with its article, for messages.
std::string KindWithArticle(Value::Kind kind);

}  // namespace liftgym
