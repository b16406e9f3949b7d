// Object descriptions of the tactile cell against the paper's published numbers (Table I,
// Table II, Fig. 4, Fig. 7, object 1's size) and against closed-form mechanics worked out by hand
// (uniform-box inertia, CoM of shell + insert, Eq. 8), plus every refusal of bad input.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <unistd.h>

#include "liftgym/env/errors.h"
#include "tactile/object_description.h"

namespace liftgym::tactile {
namespace {

// --- published numbers (shared/reference/paper-results.md) ----------------------------------

// Table I, lambda_x of the Fig. 4 objects 1..12.
constexpr std::array<double, 12> kTableILambdaX{0.784, 0.865, 0.897, 0.579, 0.600, 0.428,
                                                0.998, 0.291, 0.833, 0.909, 0.218, 0.769};
// Table II, lambda_x of the three manufactured objects.
constexpr std::array<double, 3> kTableIILambdaX{0.927, 0.784, 0.346};
// Fig. 4 labels: stiffness, texture, CoM, objects 1..12.
constexpr std::array<const char*, 12> kFig4Stiffness{"+", "++", "+", "++", "++", "+",
                                                     "-", "-",  "-", "-",  "-",  "-"};
constexpr std::array<const char*, 12> kFig4Texture{"-", "-", "++", "-", "++", "-",
                                                   "-", "-", "+",  "++", "+", "++"};
constexpr std::array<const char*, 12> kFig4Com{"+", "+",  "+", "+",  "+",  "++",
                                               "0", "++", "+", "0", "++", "+"};
// Fig. 7 labels of the Table II objects (all S +, T -).
constexpr std::array<const char*, 3> kFig7Com{"0", "+", "++"};
// Object 1's measured size, Sec. IV-A (read as cm).
constexpr double kObject1Length = 0.400, kObject1Width = 0.038, kObject1Height = 0.060;

// The catalogue is built so that lambda_x is the published value to rounding; 1e-9 is far
// tighter than the 1e-3 of the printed digits.
constexpr double kLambdaTolerance = 1e-9;

std::string Fig4Name(int n) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "object%02d", n);
  return buf;
}
const std::array<std::string, 3> kTableIINames{"tableII_a", "tableII_b", "tableII_c"};

Value Vec(std::initializer_list<double> x) {
  return Value::Of(Tensor::FromValues<double>({static_cast<std::int64_t>(x.size())}, x));
}

// A valid inline description: a 400 x 40 x 60 mm bar, 0.2 kg shell, one 0.1 kg insert.
Value BaseObject() {
  Value insert = Value::Dict();
  insert.Set("centre", Vec({0.15, 0, 0}))
      .Set("size", Vec({0.02, 0.02, 0.02}))
      .Set("mass", Value::Number(0.1));
  Value inserts = Value::Dict();
  inserts.Set("0", insert);
  Value o = Value::Dict();
  o.Set("name", Value::Text("bar"))
      .Set("size", Vec({0.4, 0.04, 0.06}))
      .Set("shell_mass", Value::Number(0.2))
      .Set("inserts", inserts)
      .Set("stiffness_class", Value::Text("+"))
      .Set("texture_class", Value::Text("-"));
  return o;
}

// Replaces one field of the first insert.
Value WithInsertField(const std::string& key, Value v) {
  Value o = BaseObject();
  Value insert = *o.At("inserts").Find("0");
  insert.Set(key, std::move(v));
  Value inserts = Value::Dict();
  inserts.Set("0", insert);
  o.Set("inserts", inserts);
  return o;
}

std::string ErrorOf(const std::function<void()>& f, ErrorCode expected = ErrorCode::kInvalidArgument) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), expected) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error thrown";
  return "";
}

std::string ParseError(const Value& v) {
  return ErrorOf([&] { ParseObjectDescription(v); });
}

std::filesystem::path TempFile(const std::string& stem, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() /
                    (stem + "_" + std::to_string(::getpid()) + ".json");
  std::ofstream(path) << text;
  return path;
}

// --- the catalogue against the paper ------------------------------------------------------

TEST(ObjectCatalogue, HasTheFig4AndTableIIObjects) {
  std::vector<std::string> expected;
  for (int n = 1; n <= 12; ++n) expected.push_back(Fig4Name(n));
  for (const auto& name : kTableIINames) expected.push_back(name);
  EXPECT_EQ(BuiltinObjectNames(), expected);
}

TEST(ObjectCatalogue, EveryFileLoadsUnderItsName) {
  for (const auto& name : BuiltinObjectNames()) {
    const ObjectDescription d = LoadBuiltinObject(name);
    EXPECT_EQ(d.name, name);
    EXPECT_FALSE(d.source.empty()) << name << " must say where its numbers come from";
    EXPECT_FALSE(d.inserts.empty()) << name;
  }
}

TEST(ObjectCatalogue, LambdaXIsTableI) {
  for (int n = 1; n <= 12; ++n) {
    const ObjectDescription d = LoadBuiltinObject(Fig4Name(n));
    EXPECT_NEAR(d.ComFeature().x(), kTableILambdaX[static_cast<std::size_t>(n - 1)],
                kLambdaTolerance)
        << Fig4Name(n);
  }
}

TEST(ObjectCatalogue, LambdaXIsTableII) {
  for (std::size_t i = 0; i < 3; ++i) {
    const ObjectDescription d = LoadBuiltinObject(kTableIINames[i]);
    EXPECT_NEAR(d.ComFeature().x(), kTableIILambdaX[i], kLambdaTolerance) << kTableIINames[i];
  }
}

TEST(ObjectCatalogue, CentreOfMassLiesOnTheMainAxis) {
  for (const auto& name : BuiltinObjectNames()) {
    const ObjectDescription d = LoadBuiltinObject(name);
    EXPECT_DOUBLE_EQ(d.ComFeature().y(), 1.0) << name;
    EXPECT_DOUBLE_EQ(d.ComFeature().z(), 1.0) << name;
  }
}

TEST(ObjectCatalogue, ClassLabelsAreFig4AndFig7) {
  for (int n = 1; n <= 12; ++n) {
    const ObjectDescription d = LoadBuiltinObject(Fig4Name(n));
    const auto i = static_cast<std::size_t>(n - 1);
    ASSERT_TRUE(d.stiffness_class && d.texture_class && d.com_class) << Fig4Name(n);
    EXPECT_EQ(Label(*d.stiffness_class), kFig4Stiffness[i]) << Fig4Name(n);
    EXPECT_EQ(Label(*d.texture_class), kFig4Texture[i]) << Fig4Name(n);
    EXPECT_EQ(Label(*d.com_class), kFig4Com[i]) << Fig4Name(n);
  }
  for (std::size_t i = 0; i < 3; ++i) {
    const ObjectDescription d = LoadBuiltinObject(kTableIINames[i]);
    ASSERT_TRUE(d.stiffness_class && d.texture_class && d.com_class);
    EXPECT_EQ(Label(*d.stiffness_class), "+");
    EXPECT_EQ(Label(*d.texture_class), "-");
    EXPECT_EQ(Label(*d.com_class), kFig7Com[i]);
  }
}

// The published labels and numbers agree in order: every "0" object has a larger lambda_x than
// every "+" object, and every "+" one than every "++" one.
TEST(ObjectCatalogue, ComClassOrdersLambdaX) {
  std::map<ComClass, std::pair<double, double>> range;  // min, max lambda_x per class
  for (const auto& name : BuiltinObjectNames()) {
    const ObjectDescription d = LoadBuiltinObject(name);
    auto [it, fresh] = range.try_emplace(*d.com_class, 2.0, -1.0);
    it->second.first = std::min(it->second.first, d.ComFeature().x());
    it->second.second = std::max(it->second.second, d.ComFeature().x());
  }
  ASSERT_EQ(range.size(), 3u);
  EXPECT_GT(range[ComClass::kAtCentre].first, range[ComClass::kOffCentre].second);
  EXPECT_GT(range[ComClass::kOffCentre].first, range[ComClass::kFarOffCentre].second);
}

TEST(ObjectCatalogue, TableIIObjectsAreIdenticalOutside) {
  const ObjectDescription a = LoadBuiltinObject(kTableIINames[0]);
  for (std::size_t i = 1; i < 3; ++i) {
    const ObjectDescription b = LoadBuiltinObject(kTableIINames[i]);
    EXPECT_EQ(b.size, a.size) << kTableIINames[i];
    EXPECT_EQ(b.TotalMass(), a.TotalMass());
    EXPECT_EQ(b.shell_mass, a.shell_mass);
    EXPECT_EQ(b.friction, a.friction);
    EXPECT_EQ(b.contact_stiffness, a.contact_stiffness);
    EXPECT_EQ(b.contact_damping, a.contact_damping);
    EXPECT_EQ(b.rgba, a.rgba);
    // ... and different inside.
    EXPECT_GT(std::abs(b.CentreOfMass().x() - a.CentreOfMass().x()), 0.005);
  }
}

TEST(ObjectCatalogue, Object1HasTheMeasuredSize) {
  const ObjectDescription d = LoadBuiltinObject("object01");
  EXPECT_DOUBLE_EQ(d.size.x(), kObject1Length);
  EXPECT_DOUBLE_EQ(d.size.y(), kObject1Width);
  EXPECT_DOUBLE_EQ(d.size.z(), kObject1Height);
}

// The brief for the chosen values: bars a Robotiq pinch can take (width <= 60 mm, length
// 200-400 mm along x, the longest edge), 0.2-0.8 kg, object 1 about 0.3 kg.
TEST(ObjectCatalogue, SizesAndMassesArePlausibleBars) {
  for (const auto& name : BuiltinObjectNames()) {
    const ObjectDescription d = LoadBuiltinObject(name);
    EXPECT_LE(d.size.y(), 0.060 + 1e-12) << name;
    EXPECT_GE(d.size.x(), 0.200) << name;
    EXPECT_LE(d.size.x(), 0.400 + 1e-12) << name;
    EXPECT_GT(d.size.x(), d.size.y()) << name;
    EXPECT_GT(d.size.x(), d.size.z()) << name;
    EXPECT_GE(d.TotalMass(), 0.2 - 1e-12) << name;
    EXPECT_LE(d.TotalMass(), 0.8) << name;
  }
  EXPECT_NEAR(LoadBuiltinObject("object01").TotalMass(), 0.3, 0.05);
}

TEST(ObjectCatalogue, FrictionAndContactComeFromTheClassTables) {
  for (const auto& name : BuiltinObjectNames()) {
    const ObjectDescription d = LoadBuiltinObject(name);
    EXPECT_EQ(d.friction, ValuesOf(*d.texture_class).friction) << name;
    EXPECT_EQ(d.contact_stiffness, ValuesOf(*d.stiffness_class).contact_stiffness) << name;
    EXPECT_EQ(d.contact_damping, ValuesOf(*d.stiffness_class).contact_damping) << name;
  }
}

TEST(ObjectCatalogue, ClassTablesAreOrdered) {
  for (std::size_t i = 1; i < kStiffnessClassTable.size(); ++i) {
    EXPECT_GT(kStiffnessClassTable[i].contact_stiffness, kStiffnessClassTable[i - 1].contact_stiffness);
    EXPECT_GT(kTextureClassTable[i].friction, kTextureClassTable[i - 1].friction);
  }
}

TEST(ObjectCatalogue, RoundTripsThroughValue) {
  for (const auto& name : BuiltinObjectNames()) {
    const ObjectDescription d = LoadBuiltinObject(name);
    EXPECT_EQ(ParseObjectDescription(ObjectDescriptionToValue(d)), d) << name;
  }
}

TEST(ObjectCatalogue, UnknownNameListsTheKnownOnes) {
  const std::string msg = ErrorOf([] { LoadBuiltinObject("object13"); });
  EXPECT_NE(msg.find("\"object13\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("object12"), std::string::npos) << msg;
  EXPECT_NE(msg.find("tableII_c"), std::string::npos) << msg;
}

TEST(ObjectCatalogue, MissingAssetsDirIsNotFoundWithThePath) {
  const std::string msg =
      ErrorOf([] { LoadBuiltinObject("object01", "/nonexistent/assets"); }, ErrorCode::kNotFound);
  EXPECT_NE(msg.find("/nonexistent/assets/tactile/objects/object01.json"), std::string::npos) << msg;
}

TEST(ObjectCatalogue, OptionTakesANameOrAnInlineDict) {
  EXPECT_EQ(ObjectFromOption(Value::Text("object03")).name, "object03");
  EXPECT_EQ(ObjectFromOption(BaseObject()).name, "bar");
  const std::string msg = ErrorOf([] { ObjectFromOption(Value::Number(3)); });
  EXPECT_NE(msg.find("object: expected a catalogue name (text) or a dict"), std::string::npos) << msg;
  const std::string unknown = ErrorOf([] { ObjectFromOption(Value::Text("cube")); });
  EXPECT_EQ(unknown.rfind("object: unknown catalogue object \"cube\"", 0), 0u) << unknown;
}

// --- closed-form mechanics ----------------------------------------------------------------

ObjectDescription Box(double mass, double a, double b, double c) {
  ObjectDescription d;
  d.size = {a, b, c};
  d.shell_mass = mass;
  d.friction = 0.5;
  d.contact_stiffness = 1e4;
  d.contact_damping = 10;
  return d;
}

TEST(ObjectMechanics, UniformBoxInertiaIsTheClosedForm) {
  const double m = 0.7, a = 0.3, b = 0.05, c = 0.04;
  const ObjectDescription d = Box(m, a, b, c);
  EXPECT_DOUBLE_EQ(d.TotalMass(), m);
  EXPECT_EQ(d.CentreOfMass(), Eigen::Vector3d::Zero());
  const Eigen::Matrix3d inertia = d.InertiaAboutCentreOfMass();
  EXPECT_NEAR(inertia(0, 0), m / 12 * (b * b + c * c), 1e-15);
  EXPECT_NEAR(inertia(1, 1), m / 12 * (a * a + c * c), 1e-15);
  EXPECT_NEAR(inertia(2, 2), m / 12 * (a * a + b * b), 1e-15);
  EXPECT_EQ(inertia(0, 1), 0.0);
  EXPECT_EQ(inertia(0, 2), 0.0);
  EXPECT_EQ(inertia(1, 2), 0.0);
  EXPECT_EQ(d.ComFeature(), Eigen::Vector3d::Ones());  // Eq. 8: 1 at the centre
}

TEST(ObjectMechanics, ShellPlusInsertByHand) {
  // 0.2 kg shell 400 x 40 x 60 mm, 0.1 kg cube of 20 mm centred at x = 150 mm.
  const ObjectDescription d = ParseObjectDescription(BaseObject());
  EXPECT_DOUBLE_EQ(d.TotalMass(), 0.3);
  // CoM: 0.1 * 0.15 / 0.3 = 0.05 m; edge split 0.25 / 0.15 -> lambda_x = 0.6.
  EXPECT_NEAR(d.CentreOfMass().x(), 0.05, 1e-15);
  EXPECT_EQ(d.CentreOfMass().y(), 0.0);
  EXPECT_EQ(d.CentreOfMass().z(), 0.0);
  EXPECT_NEAR(d.ComFeature().x(), 0.6, 1e-14);
  EXPECT_EQ(d.ComFeature().y(), 1.0);
  EXPECT_EQ(d.ComFeature().z(), 1.0);
  // Inertia about the CoM: each box about its centre, then the parallel-axis term m d^2 with the
  // shell 0.05 m and the insert 0.10 m from the CoM along x.
  const double shell_xx = 0.2 / 12 * (0.04 * 0.04 + 0.06 * 0.06);
  const double shell_yy = 0.2 / 12 * (0.4 * 0.4 + 0.06 * 0.06) + 0.2 * 0.05 * 0.05;
  const double shell_zz = 0.2 / 12 * (0.4 * 0.4 + 0.04 * 0.04) + 0.2 * 0.05 * 0.05;
  const double cube = 0.1 / 12 * (2 * 0.02 * 0.02);
  const Eigen::Matrix3d inertia = d.InertiaAboutCentreOfMass();
  EXPECT_NEAR(inertia(0, 0), shell_xx + cube, 1e-15);
  EXPECT_NEAR(inertia(1, 1), shell_yy + cube + 0.1 * 0.1 * 0.1, 1e-15);
  EXPECT_NEAR(inertia(2, 2), shell_zz + cube + 0.1 * 0.1 * 0.1, 1e-15);
  EXPECT_NEAR(inertia(0, 1), 0.0, 1e-18);
}

TEST(ObjectMechanics, OffAxisInsertGivesTheTwoBodyProductsOfInertia) {
  // Two masses m1, m2 whose centres differ by D: about their common CoM the product of inertia
  // is I_ij = -mu D_i D_j with the reduced mass mu = m1 m2 / (m1 + m2).
  ObjectDescription d = Box(0.3, 0.3, 0.06, 0.06);
  d.inserts.push_back({"w", {0.1, 0.01, 0.02}, {0.01, 0.01, 0.01}, 0.1, ""});
  const double mu = 0.3 * 0.1 / 0.4;
  const Eigen::Matrix3d inertia = d.InertiaAboutCentreOfMass();
  EXPECT_NEAR(inertia(0, 1), -mu * 0.1 * 0.01, 1e-15);
  EXPECT_NEAR(inertia(0, 2), -mu * 0.1 * 0.02, 1e-15);
  EXPECT_NEAR(inertia(1, 2), -mu * 0.01 * 0.02, 1e-15);
  EXPECT_EQ(inertia(1, 0), inertia(0, 1));
  // CoM = 0.1 / 0.4 of the way to the insert; lambda_y: 0.0325 / 0.0275 split -> 0.0275/0.0325.
  EXPECT_NEAR(d.CentreOfMass().y(), 0.0025, 1e-15);
  EXPECT_NEAR(d.ComFeature().y(), (0.03 - 0.0025) / (0.03 + 0.0025), 1e-14);
  EXPECT_NEAR(d.ComFeature().z(), (0.03 - 0.005) / (0.03 + 0.005), 1e-14);
}

TEST(ObjectMechanics, LambdaOfHandCases) {
  // CoM at a quarter of the length from the centre: segments L/4 and 3L/4 -> 1/3, either side.
  for (double side : {+1.0, -1.0}) {
    ObjectDescription d = Box(0.0, 0.4, 0.04, 0.04);
    d.inserts.push_back({"w", {side * 0.1, 0, 0}, {0.01, 0.01, 0.01}, 0.2, ""});
    EXPECT_NEAR(d.ComFeature().x(), 1.0 / 3.0, 1e-14) << side;
  }
  // A massless shell and a thin insert flush with the -x end: the CoM is 2.5 mm from the end.
  ObjectDescription end = Box(0.0, 0.4, 0.04, 0.04);
  end.inserts.push_back({"w", {-0.2 + 0.0025, 0, 0}, {0.005, 0.01, 0.01}, 0.2, ""});
  EXPECT_NO_THROW(ValidateObjectDescription(end));
  EXPECT_NEAR(end.ComFeature().x(), 0.0025 / 0.3975, 1e-12);
}

// The catalogue generator's rule: a CoM at |c| = (L/2)(1 - lambda)/(1 + lambda) reproduces any
// lambda through Eq. 8.
TEST(ObjectMechanics, InsertPlacementReproducesAnyLambda) {
  for (double lambda : {0.05, 0.218, 0.5, 0.784, 0.999, 1.0}) {
    const double length = 0.3, total = 0.4, insert_mass = 0.3;
    const double c = length / 2 * (1 - lambda) / (1 + lambda);
    ObjectDescription d = Box(total - insert_mass, length, 0.04, 0.04);
    d.inserts.push_back({"w", {c * total / insert_mass, 0, 0}, {0.005, 0.01, 0.01}, insert_mass, ""});
    EXPECT_NEAR(d.ComFeature().x(), lambda, 1e-12) << lambda;
  }
}

// --- bad input: every message names the field ---------------------------------------------

struct BadCase {
  const char* what;
  std::function<Value()> make;
  const char* expected;  // a substring of the message
};

TEST(ObjectParsing, AcceptsTheBaseAndUsesTheClassTables) {
  const ObjectDescription d = ParseObjectDescription(BaseObject());
  EXPECT_EQ(d.friction, ValuesOf(TextureClass::kVeryFine).friction);
  EXPECT_EQ(d.contact_stiffness, ValuesOf(StiffnessClass::kHard).contact_stiffness);
  EXPECT_EQ(d.contact_damping, ValuesOf(StiffnessClass::kHard).contact_damping);
  EXPECT_FALSE(d.com_class.has_value());
  ASSERT_EQ(d.inserts.size(), 1u);
  EXPECT_EQ(d.inserts[0].name, "0");
}

TEST(ObjectParsing, ExplicitNumbersOverrideTheClasses) {
  Value o = BaseObject();
  o.Set("friction", Value::Number(1.5))
      .Set("contact_stiffness", Value::Integer(5000))
      .Set("contact_damping", Value::Number(7));
  const ObjectDescription d = ParseObjectDescription(o);
  EXPECT_EQ(d.friction, 1.5);
  EXPECT_EQ(d.contact_stiffness, 5000.0);
  EXPECT_EQ(d.contact_damping, 7.0);
}

TEST(ObjectParsing, AcceptsAnyNumericTensorForVectors) {
  Value o = BaseObject();
  o.Set("size", Value::Of(Tensor::FromValues<float>({3}, {0.4f, 0.04f, 0.06f})));
  EXPECT_NEAR(ParseObjectDescription(o).size.y(), 0.04, 1e-7);
  o.Set("size", Value::Of(Tensor::FromValues<std::int64_t>({3}, {1, 1, 1})));
  EXPECT_EQ(ParseObjectDescription(o).size, Eigen::Vector3d::Ones());
}

TEST(ObjectParsing, NamedInsertsPrintAsFields) {
  Value o = BaseObject();
  Value insert = *o.At("inserts").Find("0");
  insert.Set("mass", Value::Number(-1));
  Value inserts = Value::Dict();
  inserts.Set("lead", insert);
  o.Set("inserts", inserts);
  EXPECT_EQ(ParseError(o), "object.inserts.lead.mass = -1 must be > 0");
}

TEST(ObjectParsing, EveryBadInputNamesItsField) {
  const std::vector<BadCase> cases = {
      {"negative width", [] { return BaseObject().Set("size", Vec({0.4, -0.02, 0.06})); },
       "object.size[1] = -0.02 must be > 0"},
      {"millimetres", [] { return BaseObject().Set("size", Vec({400, 40, 60})); },
       "object.size[0] = 400 must be <= 2 m (sizes are in metres)"},
      {"two sizes", [] { return BaseObject().Set("size", Vec({0.4, 0.04})); },
       "object.size: expected 3 numbers, got a float64[2] tensor"},
      {"size as text", [] { return BaseObject().Set("size", Value::Text("big")); },
       "object.size: expected 3 numbers, got a text"},
      {"bool tensor size",
       [] { return BaseObject().Set("size", Value::Of(Tensor(DType::kBool, {3}))); },
       "object.size: expected 3 numbers, got a bool[3] tensor"},
      {"nan size",
       [] { return BaseObject().Set("size", Vec({0.4, std::nan(""), 0.06})); },
       "object.size[1] = nan must be finite"},
      {"no size",
       [] {
         Value o = Value::Dict();
         o.Set("shell_mass", Value::Number(0.2)).Set("texture_class", Value::Text("+"));
         return o;
       },
       "object.size: missing (required)"},
      {"no shell mass",
       [] {
         Value o = Value::Dict();
         o.Set("size", Vec({0.4, 0.04, 0.06}));
         return o;
       },
       "object.shell_mass: missing (required)"},
      {"negative shell", [] { return BaseObject().Set("shell_mass", Value::Number(-0.1)); },
       "object.shell_mass = -0.1 must be in [0, 100]"},
      {"insert mass as text", [] { return WithInsertField("mass", Value::Text("heavy")); },
       "object.inserts[0].mass: expected a number, got a text"},
      {"insert centre count", [] { return WithInsertField("centre", Vec({0.1, 0})); },
       "object.inserts[0].centre: expected 3 numbers, got a float64[2] tensor"},
      {"insert zero size", [] { return WithInsertField("size", Vec({0.01, 0.01, 0})); },
       "object.inserts[0].size[2] = 0 must be > 0"},
      {"insert zero mass", [] { return WithInsertField("mass", Value::Number(0)); },
       "object.inserts[0].mass = 0 must be > 0"},
      {"insert unknown field", [] { return WithInsertField("center", Vec({0, 0, 0})); },
       "object.inserts[0].center is not a known field; known: centre, size, mass, note"},
      {"insert missing mass",
       [] {
         Value o = BaseObject();
         Value insert = Value::Dict();
         insert.Set("centre", Vec({0, 0, 0})).Set("size", Vec({0.01, 0.01, 0.01}));
         Value inserts = Value::Dict();
         inserts.Set("0", insert);
         return o.Set("inserts", inserts);
       },
       "object.inserts[0].mass: missing (required)"},
      {"insert outside", [] { return WithInsertField("centre", Vec({0.195, 0, 0})); },
       "object.inserts[0] does not fit inside the outer box: along x it spans [0.185, 0.205] m, "
       "the object [-0.2, 0.2] m"},
      {"insert outside in z", [] { return WithInsertField("centre", Vec({0, 0, -0.025})); },
       "object.inserts[0] does not fit inside the outer box: along z"},
      {"overlapping inserts",
       [] {
         Value o = BaseObject();
         Value inserts = o.At("inserts");
         Value second = *inserts.Find("0");
         second.Set("centre", Vec({0.16, 0.005, 0}));
         inserts.Set("1", second);
         return o.Set("inserts", inserts);
       },
       "object.inserts[1] overlaps object.inserts[0]"},
      {"inserts as number", [] { return BaseObject().Set("inserts", Value::Number(1)); },
       "object.inserts: expected a dict of inserts keyed by name"},
      {"insert as number",
       [] {
         Value inserts = Value::Dict();
         inserts.Set("0", Value::Number(1));
         return BaseObject().Set("inserts", inserts);
       },
       "object.inserts[0]: expected a dict (centre, size, mass), got a number"},
      {"no mass at all",
       [] {
         Value o = BaseObject();
         o.Set("shell_mass", Value::Number(0)).Set("inserts", Value::Dict());
         return o;
       },
       "object: total mass (shell_mass + inserts) = 0 kg must be > 0"},
      {"friction too high", [] { return BaseObject().Set("friction", Value::Number(2.5)); },
       "object.friction = 2.5 must be in [0, 2]"},
      {"friction as flag", [] { return BaseObject().Set("friction", Value::Flag(true)); },
       "object.friction: expected a number, got a flag"},
      {"no friction nor texture",
       [] {
         Value o = Value::Dict();
         o.Set("size", Vec({0.4, 0.04, 0.06})).Set("shell_mass", Value::Number(0.2));
         return o;
       },
       "object.friction: missing; give friction or texture_class"},
      {"no stiffness nor class",
       [] {
         Value o = Value::Dict();
         o.Set("size", Vec({0.4, 0.04, 0.06}))
             .Set("shell_mass", Value::Number(0.2))
             .Set("friction", Value::Number(0.5));
         return o;
       },
       "object.contact_stiffness: missing; give contact_stiffness or stiffness_class"},
      {"zero stiffness", [] { return BaseObject().Set("contact_stiffness", Value::Number(0)); },
       "object.contact_stiffness = 0 must be > 0"},
      {"negative damping", [] { return BaseObject().Set("contact_damping", Value::Number(-1)); },
       "object.contact_damping = -1 must be in [0, 1000000]"},
      {"bad stiffness class", [] { return BaseObject().Set("stiffness_class", Value::Text("+++")); },
       "object.stiffness_class = \"+++\" must be one of -, +, ++"},
      {"bad texture class", [] { return BaseObject().Set("texture_class", Value::Text("0")); },
       "object.texture_class = \"0\" must be one of -, +, ++"},
      {"bad com class", [] { return BaseObject().Set("com_class", Value::Text("-")); },
       "object.com_class = \"-\" must be one of 0, +, ++"},
      {"class as number", [] { return BaseObject().Set("com_class", Value::Integer(0)); },
       "object.com_class: expected a text, got an integer"},
      {"rgba out of range", [] { return BaseObject().Set("rgba", Vec({1, 0.5, 1.5, 1})); },
       "object.rgba[2] = 1.5 must be in [0, 1]"},
      {"rgba of three", [] { return BaseObject().Set("rgba", Vec({1, 0.5, 0.5})); },
       "object.rgba: expected 4 numbers, got a float64[3] tensor"},
      {"empty name", [] { return BaseObject().Set("name", Value::Text("")); },
       "object.name must not be empty"},
      {"unknown field", [] { return BaseObject().Set("colour", Vec({1, 0, 0, 1})); },
       "object.colour is not a known field; known: name, source, note, size, shell_mass, "
       "inserts, stiffness_class, texture_class, com_class, friction, contact_stiffness, "
       "contact_damping, rgba"},
      {"not a dict", [] { return Value::Text("object01"); },
       "object: expected a dict describing the object, got a text"},
  };
  for (const BadCase& c : cases) {
    const std::string msg = ParseError(c.make());
    EXPECT_NE(msg.find(c.expected), std::string::npos)
        << c.what << "\n  got:      " << msg << "\n  expected: " << c.expected;
    EXPECT_EQ(msg.rfind("object", 0), 0u) << c.what << ": message must start with the path: " << msg;
  }
}

TEST(ObjectParsing, ContextNamesTheOption) {
  const std::string msg = ErrorOf(
      [] { ParseObjectDescription(BaseObject().Set("size", Vec({0.4, -0.02, 0.06})), "reset option 'object'"); });
  EXPECT_EQ(msg, "reset option 'object'.size[1] = -0.02 must be > 0");
}

TEST(ObjectParsing, HandBuiltDescriptionsAreValidated) {
  ObjectDescription d = Box(0.2, 0.3, 0.04, 0.04);
  d.inserts.push_back({"", {0.2, 0, 0}, {0.01, 0.01, 0.01}, 0.1, ""});
  EXPECT_EQ(ErrorOf([&] { ValidateObjectDescription(d); }),
            "object.inserts[0] does not fit inside the outer box: along x it spans [0.195, 0.205] "
            "m, the object [-0.15, 0.15] m");
}

// --- JSON ----------------------------------------------------------------------------------

constexpr const char* kGoodJson = R"({
  "name": "bar",
  "size": [0.4, 0.04, 0.06],
  "shell_mass": 0.2,
  "inserts": [{"centre": [0.15, 0, 0], "size": [0.02, 0.02, 0.02], "mass": 0.1}],
  "stiffness_class": "+",
  "texture_class": "-"
})";

TEST(ObjectJson, ParsesLikeTheValueForm) {
  EXPECT_EQ(ParseObjectJson(kGoodJson, "inline.json"), ParseObjectDescription(BaseObject()));
}

TEST(ObjectJson, ConvertsJsonKinds) {
  const Value v = JsonTextToValue(
      R"({"i": 3, "x": 2.5, "t": "a", "f": true, "n": null, "ints": [1, 2], "mixed": [1, 2.5],
          "grid": [[1, 2, 3], [4, 5, 6]], "flags": [true, false], "empty": [],
          "list": [{"a": 1}, {"a": 2}]})",
      "kinds.json");
  EXPECT_EQ(v.At("i"), Value::Integer(3));
  EXPECT_EQ(v.At("x"), Value::Number(2.5));
  EXPECT_EQ(v.At("t"), Value::Text("a"));
  EXPECT_EQ(v.At("f"), Value::Flag(true));
  EXPECT_TRUE(v.At("n").is_none());
  EXPECT_EQ(v.At("ints").tensor().TypeString(), "int64[2]");
  EXPECT_EQ(v.At("mixed").tensor().TypeString(), "float64[2]");
  EXPECT_EQ(v.At("grid").tensor().TypeString(), "int64[2, 3]");
  EXPECT_EQ(v.At("grid").tensor().AsDouble(4), 5.0);
  EXPECT_EQ(v.At("flags").tensor().TypeString(), "bool[2]");
  EXPECT_EQ(v.At("empty").tensor().size(), 0);
  EXPECT_EQ(v.At("list").keys(), (std::vector<std::string>{"0", "1"}));
  EXPECT_EQ(v.At("list").At("1").At("a"), Value::Integer(2));
  EXPECT_EQ(v.keys().front(), "i");  // order kept
}

TEST(ObjectJson, SameErrorsAsTheValueFormWithTheSource) {
  const std::string json = R"({"size": [0.4, -0.02, 0.06], "shell_mass": 0.2, "friction": 0.5,
                               "stiffness_class": "+"})";
  const std::string from_json = ErrorOf([&] { ParseObjectJson(json, "my.json"); });
  Value o = Value::Dict();
  o.Set("size", Vec({0.4, -0.02, 0.06}))
      .Set("shell_mass", Value::Number(0.2))
      .Set("friction", Value::Number(0.5))
      .Set("stiffness_class", Value::Text("+"));
  EXPECT_EQ(from_json, "my.json: " + ParseError(o));
  EXPECT_EQ(from_json, "my.json: object.size[1] = -0.02 must be > 0");
}

TEST(ObjectJson, InsertArrayErrorsUseIndices) {
  const std::string json = R"({"size": [0.4, 0.04, 0.06], "shell_mass": 0.2, "texture_class": "-",
      "stiffness_class": "+", "inserts": [{"centre": [0, 0, 0], "size": [0.01, 0.01, 0.01],
      "mass": "heavy"}]})";
  EXPECT_EQ(ErrorOf([&] { ParseObjectJson(json, "a.json"); }),
            "a.json: object.inserts[0].mass: expected a number, got a text");
}

TEST(ObjectJson, MixedArrayNamesThePath) {
  const std::string msg =
      ErrorOf([] { ParseObjectJson(R"({"size": [0.4, "wide", 0.06]})", "m.json"); });
  EXPECT_EQ(msg, "m.json: object.size: a JSON array must hold only numbers, only booleans or "
                 "only objects");
  const std::string ragged =
      ErrorOf([] { ParseObjectJson(R"({"size": [[0.4], [0.04, 0.06]]})", "r.json"); });
  EXPECT_EQ(ragged, "r.json: object.size: nested arrays must be rectangular");
}

TEST(ObjectJson, SyntaxErrorGivesFileLineAndColumn) {
  const std::string msg = ErrorOf([] {
    ParseObjectJson("{\n  \"size\": [0.4, 0.04, 0.06],\n  \"shell_mass\" 0.2\n}", "broken.json");
  });
  // The offending token "0.2" spans columns 16-18 of line 3; the parser reports where it stopped
  // reading, inside or at the end of that token.
  const std::string prefix = "broken.json: JSON parse error at line 3, column ";
  ASSERT_EQ(msg.rfind(prefix, 0), 0u) << msg;
  const int column = std::stoi(msg.substr(prefix.size()));
  EXPECT_GE(column, 16) << msg;
  EXPECT_LE(column, 18) << msg;
  EXPECT_NE(msg.find("expected ':'"), std::string::npos) << msg;
}

TEST(ObjectJson, TopLevelMustBeAnObject) {
  EXPECT_EQ(ErrorOf([] { ParseObjectJson("[1, 2, 3]", "list.json"); }),
            "list.json: object: expected a dict describing the object, got an int64[3] tensor");
}

TEST(ObjectJson, FileErrorsNameTheFile) {
  const auto path = TempFile("bad_object", R"({"size": [0.4, 0.04, 0.06], "shell_mass": 0.2,
      "texture_class": "-", "stiffness_class": "+", "friction": 3})");
  const std::string msg = ErrorOf([&] { LoadObjectFile(path); });
  std::filesystem::remove(path);
  EXPECT_EQ(msg, path.string() + ": object.friction = 3 must be in [0, 2]");
}

TEST(ObjectJson, MissingFileIsNotFound) {
  const std::string msg =
      ErrorOf([] { LoadObjectFile("/nonexistent/object.json"); }, ErrorCode::kNotFound);
  EXPECT_EQ(msg, "cannot open object file '/nonexistent/object.json'");
}

}  // namespace
}  // namespace liftgym::tactile
