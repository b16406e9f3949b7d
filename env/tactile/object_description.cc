#include "tactile/object_description.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "liftgym/env/errors.h"

namespace liftgym::tactile {
namespace {

// Sizes above this are almost surely millimetres typed where metres are meant.
constexpr double kMaxSize = 2.0;         // m
constexpr double kMaxMass = 100.0;       // kg
constexpr double kMaxFriction = 2.0;
constexpr double kFitTolerance = 1e-9;   // m: inserts flush with the outer box still fit

[[noreturn]] void Invalid(const std::string& message) {
  Fail(ErrorCode::kInvalidArgument, message);
}

std::string Num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

std::string Describe(const Value& v) {
  if (!v.is_tensor()) return KindWithArticle(v.kind());
  const std::string type = v.tensor().TypeString();  // "int64[3]": "an int64", "a uint8"
  return (type.front() == 'i' ? "an " : "a ") + type + " tensor";
}

bool AllDigits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) {
    return std::isdigit(c) != 0;
  });
}

// "object.inserts[0]" for index-like keys (inserts from a JSON array), "object.inserts.lead"
// otherwise.
std::string InsertPath(std::string_view context, const ObjectInsert& insert, std::size_t index) {
  const std::string base = std::string(context) + ".inserts";
  if (insert.name.empty()) return base + "[" + std::to_string(index) + "]";
  if (AllDigits(insert.name)) return base + "[" + insert.name + "]";
  return base + "." + insert.name;
}

// --- range checks, each naming the path and the value -------------------------------------

void RequirePositive(const std::string& path, double x, double upper, std::string_view unit) {
  if (!(x > 0)) Invalid(path + " = " + Num(x) + " must be > 0");
  if (!(x <= upper)) {
    Invalid(path + " = " + Num(x) + " must be <= " + Num(upper) + " " + std::string(unit));
  }
}

void RequireWithin(const std::string& path, double x, double low, double high) {
  if (!(x >= low && x <= high)) {
    Invalid(path + " = " + Num(x) + " must be in [" + Num(low) + ", " + Num(high) + "]");
  }
}

void RequireFinite(const std::string& path, double x) {
  if (!std::isfinite(x)) Invalid(path + " = " + Num(x) + " must be finite");
}

const char* AxisName(int axis) { return axis == 0 ? "x" : axis == 1 ? "y" : "z"; }

bool Overlap(const ObjectInsert& a, const ObjectInsert& b) {
  for (int i = 0; i < 3; ++i) {
    const double gap = std::abs(a.centre[i] - b.centre[i]) - (a.size[i] + b.size[i]) / 2;
    if (gap >= -kFitTolerance) return false;  // separated (or touching) along this axis
  }
  return true;
}

// --- typed reads from a Value ---------------------------------------------------------------

double ReadNumber(const Value& v, const std::string& path) {
  if (v.kind() != Value::Kind::kNumber && v.kind() != Value::Kind::kInteger) {
    Invalid(path + ": expected a number, got " + Describe(v));
  }
  return v.number();
}

const std::string& ReadText(const Value& v, const std::string& path) {
  if (v.kind() != Value::Kind::kText) Invalid(path + ": expected a text, got " + Describe(v));
  return v.text();
}

// A vector of n numbers: a numeric (not bool) tensor of n elements, 1-D.
std::vector<double> ReadNumbers(const Value& v, const std::string& path, std::size_t n) {
  const std::string expected = "expected " + std::to_string(n) + " numbers";
  if (!v.is_tensor()) Invalid(path + ": " + expected + ", got " + Describe(v));
  const Tensor& t = v.tensor();
  if (t.dtype() == DType::kBool || t.shape().size() != 1 ||
      t.size() != static_cast<std::int64_t>(n)) {
    Invalid(path + ": " + expected + ", got " + Describe(v));
  }
  return t.ToDoubles();
}

Eigen::Vector3d ReadVector3(const Value& v, const std::string& path) {
  const std::vector<double> x = ReadNumbers(v, path, 3);
  for (int i = 0; i < 3; ++i) RequireFinite(path + "[" + std::to_string(i) + "]", x[static_cast<std::size_t>(i)]);
  return Eigen::Vector3d(x[0], x[1], x[2]);
}

// Refuses keys outside `known`, listing them.
void RequireKnownKeys(const Value& dict, const std::string& path,
                      std::initializer_list<std::string_view> known) {
  for (const std::string& key : dict.keys()) {
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    std::string list;
    for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
    Invalid(path + "." + key + " is not a known field; known: " + list);
  }
}

const Value& Required(const Value& dict, std::string_view key, const std::string& path) {
  const Value* v = dict.Find(key);
  if (!v) Invalid(path + "." + std::string(key) + ": missing (required)");
  return *v;
}

template <class Level, std::size_t N>
Level ReadLevel(const Value& v, const std::string& path,
                const std::array<std::pair<std::string_view, Level>, N>& labels) {
  const std::string& text = ReadText(v, path);
  std::string list;
  for (const auto& [label, level] : labels) {
    if (text == label) return level;
    list += (list.empty() ? "" : ", ") + std::string(label);
  }
  Invalid(path + " = \"" + text + "\" must be one of " + list);
}

constexpr std::array<std::pair<std::string_view, StiffnessClass>, 3> kStiffnessLabels{{
    {"-", StiffnessClass::kVerySoft}, {"+", StiffnessClass::kHard}, {"++", StiffnessClass::kVeryHard}}};
constexpr std::array<std::pair<std::string_view, TextureClass>, 3> kTextureLabels{{
    {"-", TextureClass::kVeryFine}, {"+", TextureClass::kRough}, {"++", TextureClass::kVeryRough}}};
constexpr std::array<std::pair<std::string_view, ComClass>, 3> kComLabels{{
    {"0", ComClass::kAtCentre}, {"+", ComClass::kOffCentre}, {"++", ComClass::kFarOffCentre}}};

ObjectInsert ParseInsert(const Value& v, const std::string& key, const std::string& path) {
  if (!v.is_dict()) Invalid(path + ": expected a dict (centre, size, mass), got " + Describe(v));
  RequireKnownKeys(v, path, {"centre", "size", "mass", "note"});
  ObjectInsert insert;
  insert.name = key;
  insert.centre = ReadVector3(Required(v, "centre", path), path + ".centre");
  insert.size = ReadVector3(Required(v, "size", path), path + ".size");
  insert.mass = ReadNumber(Required(v, "mass", path), path + ".mass");
  if (const Value* note = v.Find("note")) insert.note = ReadText(*note, path + ".note");
  return insert;
}

// --- JSON -> Value --------------------------------------------------------------------------

using Json = nlohmann::ordered_json;

std::string JsonPath(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

// Collects the leaves of a rectangular nested array, checking that every level has one length.
void CollectLeaves(const Json& j, const std::string& path, std::size_t depth,
                   std::vector<std::int64_t>& shape, std::vector<const Json*>& leaves) {
  if (!j.is_array()) {
    if (depth != shape.size()) Invalid(path + ": nested arrays must be rectangular");
    leaves.push_back(&j);
    return;
  }
  const auto n = static_cast<std::int64_t>(j.size());
  if (depth == shape.size()) {
    if (!leaves.empty()) Invalid(path + ": nested arrays must be rectangular");
    shape.push_back(n);
  } else if (depth > shape.size() || shape[depth] != n) {
    Invalid(path + ": nested arrays must be rectangular");
  }
  for (const Json& element : j) CollectLeaves(element, path, depth + 1, shape, leaves);
}

Value JsonToValue(const Json& j, const std::string& path);

Value JsonArrayToValue(const Json& j, const std::string& path) {
  if (j.empty()) return Value::Of(Tensor());  // float64[0]
  if (std::all_of(j.begin(), j.end(), [](const Json& e) { return e.is_object(); })) {
    Value dict = Value::Dict();
    for (std::size_t i = 0; i < j.size(); ++i) {
      dict.Set(std::to_string(i), JsonToValue(j[i], path + "[" + std::to_string(i) + "]"));
    }
    return dict;
  }
  std::vector<std::int64_t> shape;
  std::vector<const Json*> leaves;
  CollectLeaves(j, path, 0, shape, leaves);
  const bool all_bool = std::all_of(leaves.begin(), leaves.end(),
                                    [](const Json* e) { return e->is_boolean(); });
  const bool all_number = std::all_of(leaves.begin(), leaves.end(),
                                      [](const Json* e) { return e->is_number(); });
  if (all_bool) {
    std::vector<std::uint8_t> bytes;
    for (const Json* e : leaves) bytes.push_back(e->get<bool>() ? 1 : 0);
    return Value::Of(Tensor::FromBytes(
        DType::kBool, shape,
        std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size())));
  }
  if (!all_number) {
    Invalid(path + ": a JSON array must hold only numbers, only booleans or only objects");
  }
  const bool all_integer = std::all_of(leaves.begin(), leaves.end(), [](const Json* e) {
    return e->is_number_integer() &&
           !(e->is_number_unsigned() &&
             e->get<std::uint64_t>() >
                 static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()));
  });
  if (all_integer) {
    std::vector<std::int64_t> values;
    for (const Json* e : leaves) values.push_back(e->get<std::int64_t>());
    return Value::Of(Tensor::FromValues<std::int64_t>(shape, std::span<const std::int64_t>(values)));
  }
  std::vector<double> values;
  for (const Json* e : leaves) values.push_back(e->get<double>());
  return Value::Of(Tensor::FromValues<double>(shape, std::span<const double>(values)));
}

Value JsonToValue(const Json& j, const std::string& path) {
  switch (j.type()) {
    case Json::value_t::object: {
      Value dict = Value::Dict();
      for (const auto& [key, child] : j.items()) {
        if (dict.Contains(key)) Invalid(JsonPath(path, key) + ": duplicate key");
        dict.Set(key, JsonToValue(child, JsonPath(path, key)));
      }
      return dict;
    }
    case Json::value_t::array: return JsonArrayToValue(j, path);
    case Json::value_t::string: return Value::Text(j.get<std::string>());
    case Json::value_t::boolean: return Value::Flag(j.get<bool>());
    case Json::value_t::number_integer: return Value::Integer(j.get<std::int64_t>());
    case Json::value_t::number_unsigned: {
      const auto u = j.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
        Invalid(path + " = " + std::to_string(u) + " does not fit in a 64-bit signed integer");
      }
      return Value::Integer(static_cast<std::int64_t>(u));
    }
    case Json::value_t::number_float: return Value::Number(j.get<double>());
    case Json::value_t::null:
    case Json::value_t::discarded:
    case Json::value_t::binary: return Value();
  }
  return Value();
}

// Line and column (1-based) of a byte offset, as editors count them.
std::pair<std::size_t, std::size_t> LineAndColumn(std::string_view text, std::size_t byte) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i + 1 < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

std::string PrefixMessage(std::string_view prefix, const Error& e) {
  return std::string(prefix) + ": " + e.what();
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::string_view Label(StiffnessClass level) { return ValuesOf(level).label; }
std::string_view Label(TextureClass level) { return ValuesOf(level).label; }
std::string_view Label(ComClass level) {
  for (const auto& [label, l] : kComLabels) {
    if (l == level) return label;
  }
  return "?";
}

const StiffnessClassValues& ValuesOf(StiffnessClass level) {
  for (const auto& row : kStiffnessClassTable) {
    if (row.level == level) return row;
  }
  Fail(ErrorCode::kInternal, "stiffness class without a table row");
}

const TextureClassValues& ValuesOf(TextureClass level) {
  for (const auto& row : kTextureClassTable) {
    if (row.level == level) return row;
  }
  Fail(ErrorCode::kInternal, "texture class without a table row");
}

double ObjectDescription::TotalMass() const {
  double m = shell_mass;
  for (const auto& insert : inserts) m += insert.mass;
  return m;
}

Eigen::Vector3d ObjectDescription::CentreOfMass() const {
  // The shell is centred on the origin, so it only contributes to the denominator.
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const auto& insert : inserts) moment += insert.mass * insert.centre;
  return moment / TotalMass();
}

namespace {
Eigen::Matrix3d BoxInertiaAboutPoint(double mass, const Eigen::Vector3d& size,
                                     const Eigen::Vector3d& centre, const Eigen::Vector3d& point) {
  const Eigen::Vector3d s2 = size.cwiseProduct(size);
  Eigen::Matrix3d inertia = Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y())
                                .asDiagonal();
  inertia *= mass / 12.0;
  const Eigen::Vector3d d = centre - point;
  inertia += mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  return inertia;
}
}  // namespace

Eigen::Matrix3d ObjectDescription::InertiaAboutCentreOfMass() const {
  const Eigen::Vector3d com = CentreOfMass();
  Eigen::Matrix3d inertia = BoxInertiaAboutPoint(shell_mass, size, Eigen::Vector3d::Zero(), com);
  for (const auto& insert : inserts) {
    inertia += BoxInertiaAboutPoint(insert.mass, insert.size, insert.centre, com);
  }
  return inertia;
}

Eigen::Vector3d ObjectDescription::ComFeature() const {
  const Eigen::Vector3d com = CentreOfMass();
  Eigen::Vector3d lambda;
  for (int i = 0; i < 3; ++i) {
    const double toward_minus = size[i] / 2 + com[i];  // segment from the -i face to the CoM
    const double toward_plus = size[i] / 2 - com[i];
    lambda[i] = std::min(toward_minus, toward_plus) / std::max(toward_minus, toward_plus);
  }
  return lambda;
}

void ValidateObjectDescription(const ObjectDescription& d, std::string_view context) {
  const std::string ctx(context);
  for (int i = 0; i < 3; ++i) {
    RequirePositive(ctx + ".size[" + std::to_string(i) + "]", d.size[i], kMaxSize,
                    "m (sizes are in metres)");
  }
  RequireWithin(ctx + ".shell_mass", d.shell_mass, 0.0, kMaxMass);
  for (std::size_t k = 0; k < d.inserts.size(); ++k) {
    const ObjectInsert& insert = d.inserts[k];
    const std::string path = InsertPath(context, insert, k);
    for (int i = 0; i < 3; ++i) {
      const std::string index = "[" + std::to_string(i) + "]";
      RequireFinite(path + ".centre" + index, insert.centre[i]);
      RequirePositive(path + ".size" + index, insert.size[i], kMaxSize, "m (sizes are in metres)");
    }
    RequirePositive(path + ".mass", insert.mass, kMaxMass, "kg");
    for (int i = 0; i < 3; ++i) {
      const double low = insert.centre[i] - insert.size[i] / 2;
      const double high = insert.centre[i] + insert.size[i] / 2;
      if (low < -d.size[i] / 2 - kFitTolerance || high > d.size[i] / 2 + kFitTolerance) {
        Invalid(path + " does not fit inside the outer box: along " + AxisName(i) + " it spans [" +
                Num(low) + ", " + Num(high) + "] m, the object [" + Num(-d.size[i] / 2) + ", " +
                Num(d.size[i] / 2) + "] m");
      }
    }
    for (std::size_t other = 0; other < k; ++other) {
      if (Overlap(insert, d.inserts[other])) {
        Invalid(path + " overlaps " + InsertPath(context, d.inserts[other], other));
      }
    }
  }
  const double total = d.TotalMass();
  if (!(total > 0)) {
    Invalid(ctx + ": total mass (shell_mass + inserts) = " + Num(total) + " kg must be > 0");
  }
  RequireWithin(ctx + ".friction", d.friction, 0.0, kMaxFriction);
  RequirePositive(ctx + ".contact_stiffness", d.contact_stiffness, 1e9, "N/m");
  RequireWithin(ctx + ".contact_damping", d.contact_damping, 0.0, 1e6);
  for (int i = 0; i < 4; ++i) {
    RequireWithin(ctx + ".rgba[" + std::to_string(i) + "]", d.rgba[static_cast<std::size_t>(i)],
                  0.0, 1.0);
  }
}

ObjectDescription ParseObjectDescription(const Value& value, std::string_view context) {
  const std::string ctx(context);
  if (!value.is_dict()) Invalid(ctx + ": expected a dict describing the object, got " + Describe(value));
  RequireKnownKeys(value, ctx,
                   {"name", "source", "note", "size", "shell_mass", "inserts", "stiffness_class",
                    "texture_class", "com_class", "friction", "contact_stiffness",
                    "contact_damping", "rgba"});
  ObjectDescription d;
  if (const Value* v = value.Find("name")) {
    d.name = ReadText(*v, ctx + ".name");
    if (d.name.empty()) Invalid(ctx + ".name must not be empty");
  }
  if (const Value* v = value.Find("source")) d.source = ReadText(*v, ctx + ".source");
  if (const Value* v = value.Find("note")) d.note = ReadText(*v, ctx + ".note");
  d.size = ReadVector3(Required(value, "size", ctx), ctx + ".size");
  d.shell_mass = ReadNumber(Required(value, "shell_mass", ctx), ctx + ".shell_mass");

  if (const Value* inserts = value.Find("inserts")) {
    if (!inserts->is_dict()) {
      Invalid(ctx + ".inserts: expected a dict of inserts keyed by name (or, in JSON, an array), "
                    "got " + Describe(*inserts));
    }
    for (std::size_t k = 0; k < inserts->size(); ++k) {
      const std::string& key = inserts->keys()[k];
      const std::string path =
          AllDigits(key) ? ctx + ".inserts[" + key + "]" : ctx + ".inserts." + key;
      d.inserts.push_back(ParseInsert(inserts->values()[k], key, path));
    }
  }

  if (const Value* v = value.Find("stiffness_class")) {
    d.stiffness_class = ReadLevel(*v, ctx + ".stiffness_class", kStiffnessLabels);
  }
  if (const Value* v = value.Find("texture_class")) {
    d.texture_class = ReadLevel(*v, ctx + ".texture_class", kTextureLabels);
  }
  if (const Value* v = value.Find("com_class")) {
    d.com_class = ReadLevel(*v, ctx + ".com_class", kComLabels);
  }

  // Numbers override the class table; without a class they are required.
  if (const Value* v = value.Find("friction")) {
    d.friction = ReadNumber(*v, ctx + ".friction");
  } else if (d.texture_class) {
    d.friction = ValuesOf(*d.texture_class).friction;
  } else {
    Invalid(ctx + ".friction: missing; give friction or texture_class");
  }
  const std::optional<StiffnessClassValues> row =
      d.stiffness_class ? std::optional(ValuesOf(*d.stiffness_class)) : std::nullopt;
  const auto read_contact = [&](const char* key, double StiffnessClassValues::*from_class) {
    if (const Value* v = value.Find(key)) return ReadNumber(*v, ctx + "." + key);
    if (row) return (*row).*from_class;
    Invalid(ctx + "." + key + ": missing; give " + key + " or stiffness_class");
  };
  d.contact_stiffness = read_contact("contact_stiffness", &StiffnessClassValues::contact_stiffness);
  d.contact_damping = read_contact("contact_damping", &StiffnessClassValues::contact_damping);

  if (const Value* v = value.Find("rgba")) {
    const std::vector<double> rgba = ReadNumbers(*v, ctx + ".rgba", 4);
    std::copy(rgba.begin(), rgba.end(), d.rgba.begin());
  }
  ValidateObjectDescription(d, context);
  return d;
}

Value ObjectDescriptionToValue(const ObjectDescription& d) {
  auto vec = [](const Eigen::Vector3d& x) {
    const double xyz[3] = {x.x(), x.y(), x.z()};
    return Value::Of(Tensor::Vector<double>(xyz));
  };
  Value v = Value::Dict();
  v.Set("name", Value::Text(d.name));
  if (!d.source.empty()) v.Set("source", Value::Text(d.source));
  if (!d.note.empty()) v.Set("note", Value::Text(d.note));
  v.Set("size", vec(d.size));
  v.Set("shell_mass", Value::Number(d.shell_mass));
  if (!d.inserts.empty()) {
    Value inserts = Value::Dict();
    for (std::size_t k = 0; k < d.inserts.size(); ++k) {
      const ObjectInsert& insert = d.inserts[k];
      Value entry = Value::Dict();
      entry.Set("centre", vec(insert.centre));
      entry.Set("size", vec(insert.size));
      entry.Set("mass", Value::Number(insert.mass));
      if (!insert.note.empty()) entry.Set("note", Value::Text(insert.note));
      inserts.Set(insert.name.empty() ? std::to_string(k) : insert.name, std::move(entry));
    }
    v.Set("inserts", std::move(inserts));
  }
  if (d.stiffness_class) v.Set("stiffness_class", Value::Text(std::string(Label(*d.stiffness_class))));
  if (d.texture_class) v.Set("texture_class", Value::Text(std::string(Label(*d.texture_class))));
  if (d.com_class) v.Set("com_class", Value::Text(std::string(Label(*d.com_class))));
  v.Set("friction", Value::Number(d.friction));
  v.Set("contact_stiffness", Value::Number(d.contact_stiffness));
  v.Set("contact_damping", Value::Number(d.contact_damping));
  v.Set("rgba", Value::Of(Tensor::Vector<double>(std::span<const double>(d.rgba))));
  return v;
}

Value JsonTextToValue(std::string_view json_text, std::string_view source_name,
                      std::string_view root_path) {
  const std::string source(source_name);
  Json j;
  try {
    j = Json::parse(json_text.begin(), json_text.end());
  } catch (const Json::parse_error& e) {
    const auto [line, column] = LineAndColumn(json_text, e.byte);
    // nlohmann prints "[json.exception.parse_error.101] parse error at line L, column C: what";
    // keep the what, the position is given in editor form.
    std::string detail = e.what();
    const std::size_t at = detail.find("column ");
    if (at != std::string::npos && detail.find(": ", at) != std::string::npos) {
      detail = detail.substr(detail.find(": ", at) + 2);
    }
    Invalid(source + ": JSON parse error at line " + std::to_string(line) + ", column " +
            std::to_string(column) + ": " + detail);
  }
  try {
    return JsonToValue(j, std::string(root_path));
  } catch (const Error& e) {
    Invalid(PrefixMessage(source, e));
  }
}

ObjectDescription ParseObjectJson(std::string_view json_text, std::string_view source_name) {
  const Value value = JsonTextToValue(json_text, source_name, "object");
  try {
    return ParseObjectDescription(value, "object");
  } catch (const Error& e) {
    Fail(e.code(), PrefixMessage(source_name, e));
  }
}

ObjectDescription LoadObjectFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(ErrorCode::kNotFound, "cannot open object file '" + path.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) Fail(ErrorCode::kNotFound, "cannot read object file '" + path.string() + "'");
  return ParseObjectJson(text.str(), path.string());
}

std::filesystem::path DefaultAssetsDir() {
#ifdef LIFTGYM_ASSETS_DIR
  return std::filesystem::path(LIFTGYM_ASSETS_DIR);
#else
  return std::filesystem::path("assets");
#endif
}

const std::vector<std::string>& BuiltinObjectNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (int i = 1; i <= 12; ++i) {
      char buf[16];
      std::snprintf(buf, sizeof buf, "object%02d", i);
      n.emplace_back(buf);
    }
    for (const char* s : {"tableII_a", "tableII_b", "tableII_c"}) n.emplace_back(s);
    return n;
  }();
  return names;
}

std::filesystem::path BuiltinObjectPath(std::string_view name,
                                        const std::filesystem::path& assets_dir) {
  return assets_dir / "tactile" / "objects" / (std::string(name) + ".json");
}

ObjectDescription LoadBuiltinObject(std::string_view name,
                                    const std::filesystem::path& assets_dir) {
  const auto& names = BuiltinObjectNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    Invalid("unknown catalogue object \"" + std::string(name) + "\"; known: " + list);
  }
  return LoadObjectFile(BuiltinObjectPath(name, assets_dir));
}

ObjectDescription ObjectFromOption(const Value& option, std::string_view context,
                                   const std::filesystem::path& assets_dir) {
  if (option.kind() == Value::Kind::kText) {
    try {
      return LoadBuiltinObject(option.text(), assets_dir);
    } catch (const Error& e) {
      Fail(e.code(), PrefixMessage(context, e));
    }
  }
  if (!option.is_dict()) {
    Invalid(std::string(context) + ": expected a catalogue name (text) or a dict describing the "
                                   "object, got " + Describe(option));
  }
  return ParseObjectDescription(option, context);
}

}  // namespace liftgym::tactile
