// Objects of the tactile centre-of-mass cell: cuboid bars whose mass distribution is set by
// internal inserts, described as plain data that users pass inline (make/reset option
// {"object": {...}}) or load from JSON files, plus the catalogue of the paper's objects.
//
// Include as "tactile/object_description.h" with <project>/env on the include path.
// Depends on Eigen 3 and the env layer's Value/Error types; JSON is parsed with nlohmann/json
// inside object_description.cc only (no JSON type appears in this header).
//
// Paper: Yao, Kaboli, Cheng, "Tactile-based Object Center of Mass Exploration and
// Discrimination" (shared/papers/tactile-com-exploration.md): objects of Fig. 4 and Fig. 7,
// CoM feature lambda of Eq. 8, Tables I and II.
//
// Conventions (SI: metres, kilograms, newtons, seconds):
//  * Object frame: origin at the geometric centre of the outer box, x along the main axis (the
//    longest horizontal edge, "length"), y across it ("width", the pinch direction), z up
//    ("height") when the object lies on the table. The paper puts its object frame at a vertex;
//    the centre makes the symmetric cases (CoM at the centre) read as zeros.
//  * The shell is a uniform solid box of the outer size carrying `shell_mass`. Each insert is an
//    axis-aligned box inside it whose `mass` is the mass it ADDS over the shell material it
//    displaces (a lead block in a foam bar adds m_lead - m_foam_displaced). Both are uniform, so
//    the object's mass distribution is a sum of uniform boxes and its CoM and inertia follow in
//    closed form.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "liftgym/env/value.h"

namespace liftgym::tactile {

// ---------------------------------------------------------------------------------------------
// Property classes of Fig. 4 and their simulation values.

/// Stiffness class ("S" in Fig. 4), from very soft to very hard.
enum class StiffnessClass { kVerySoft, kHard, kVeryHard };
/// Texture class ("T" in Fig. 4), from very fine to very rough.
enum class TextureClass { kVeryFine, kRough, kVeryRough };
/// CoM class ("C" in Fig. 4): distance of the CoM from the geometric centre.
enum class ComClass { kAtCentre, kOffCentre, kFarOffCentre };

/// Contact parameters that stand for one stiffness class.
struct StiffnessClassValues {
  StiffnessClass level;
  std::string_view label;      ///< as printed in Fig. 4
  double contact_stiffness;    ///< N/m per contact point (btCollisionObject contact stiffness)
  double contact_damping;      ///< N s/m per contact point
  std::string_view meaning;
};

/// Friction coefficient that stands for one texture class.
struct TextureClassValues {
  TextureClass level;
  std::string_view label;  ///< as printed in Fig. 4
  double friction;         ///< this body's Bullet coefficient (Bullet multiplies both bodies')
  std::string_view meaning;
};

/// The one place where Fig. 4's stiffness classes become numbers (the paper gives none).
///
/// Bullet turns (k, d) into a per-contact spring-damper: cfm = 1 / (dt k + d),
/// erp = dt k / (dt k + d) (btSequentialImpulseConstraintSolver::setupContactConstraint).
/// For a pair of bodies it combines the stiffnesses IN SERIES, 1 / (1/k_a + 1/k_b), and ADDS the
/// dampings (btManifoldResult::calculateCombinedContact*); a body without soft contact counts as
/// k = 1e18, d = 0.1. So against the rigid table an object's own k applies, and against a soft
/// fingertip the softer of the two dominates (k = 3000 N/m fingertip: 1500, 2727, 2970 N/m).
///
/// Stiffnesses are a decade apart: 3e3 N/m is a sponge-like bar (a 3 N pinch sinks 1 mm),
/// 3e4 N/m hard plastic or wood under a silicone-covered tip, 3e5 N/m metal-hard. Damping is
/// critical, d = 2 sqrt(k m), for m = 0.1 kg (a quarter of a 0.4 kg bar resting on four corner
/// contacts), so contacts settle without ringing in about 2 / sqrt(k / m): 12, 4, 1 ms.
inline constexpr std::array<StiffnessClassValues, 3> kStiffnessClassTable{{
    {StiffnessClass::kVerySoft, "-", 3.0e3, 35.0, "very soft (sponge, soft foam)"},
    {StiffnessClass::kHard, "+", 3.0e4, 110.0, "hard (wood, hard plastic, 3D print)"},
    {StiffnessClass::kVeryHard, "++", 3.0e5, 350.0, "very hard (metal, hard resin)"},
}};

/// The one place where Fig. 4's texture classes become friction coefficients (the paper gives
/// none). The values are the object's own coefficient; Bullet multiplies it with the other
/// body's, and the fingertips are assumed to carry 1.0, so against a fingertip the pair's
/// coefficient is the value below. Silicone on smooth plastic or painted wood is about 0.5, on
/// rough wood or paper about 0.8, on coarse abrasive or rubber about 1.1.
inline constexpr std::array<TextureClassValues, 3> kTextureClassTable{{
    {TextureClass::kVeryFine, "-", 0.5, "very fine (smooth plastic, painted or lacquered)"},
    {TextureClass::kRough, "+", 0.8, "rough (bare wood, paper, fabric)"},
    {TextureClass::kVeryRough, "++", 1.1, "very rough (coarse abrasive, rubber mat)"},
}};

/// Fig. 4 labels: "-", "+", "++" for stiffness and texture; "0", "+", "++" for the CoM.
std::string_view Label(StiffnessClass level);
std::string_view Label(TextureClass level);
std::string_view Label(ComClass level);
const StiffnessClassValues& ValuesOf(StiffnessClass level);
const TextureClassValues& ValuesOf(TextureClass level);

// ---------------------------------------------------------------------------------------------
// The description.

/// An internal insert: an axis-aligned box in the object frame carrying extra mass.
struct ObjectInsert {
  /// Key of the insert in the description's "inserts" dict ("steel_block"); all digits when the
  /// inserts came from a JSON array.
  std::string name;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< m, object frame
  Eigen::Vector3d size = Eigen::Vector3d::Zero();    ///< m, full edge lengths along x, y, z
  double mass = 0.0;  ///< kg added over the shell material it displaces; > 0
  std::string note;   ///< free text ("steel block"), not used by the simulation

  bool operator==(const ObjectInsert& other) const = default;
};

/// A cuboid object: outer box, uniform shell, internal inserts, surface and contact properties.
/// Build one with ParseObjectDescription / LoadObjectFile / LoadBuiltinObject, which validate
/// it; a description filled in by hand should go through ValidateObjectDescription.
struct ObjectDescription {
  std::string name = "object";
  std::string source;  ///< which numbers come from the paper, which were chosen
  std::string note;

  /// Outer size (m): length along the main axis x, width y, height z.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  /// Mass of the uniform shell (kg), spread over the whole outer box; >= 0.
  double shell_mass = 0.0;
  std::vector<ObjectInsert> inserts;

  /// Coulomb coefficient of the surface (Bullet multiplies it with the other body's).
  double friction = 0.0;
  /// Soft-contact parameters, btCollisionObject::setContactStiffnessAndDamping.
  double contact_stiffness = 0.0;  ///< N/m
  double contact_damping = 0.0;    ///< N s/m

  /// Fig. 4 labels; absent when the user gave the numbers only.
  std::optional<StiffnessClass> stiffness_class;
  std::optional<TextureClass> texture_class;
  std::optional<ComClass> com_class;

  std::array<double, 4> rgba{0.6, 0.6, 0.6, 1.0};  ///< display colour, each in [0, 1]

  /// Shell plus inserts (kg).
  double TotalMass() const;
  /// Centre of mass in the object frame (m).
  Eigen::Vector3d CentreOfMass() const;
  /// Inertia tensor about the centre of mass, object-frame axes (kg m^2): each uniform box
  /// contributes (m/12) diag(b^2 + c^2, a^2 + c^2, a^2 + b^2) about its own centre, moved to the
  /// CoM by the parallel-axis theorem, m (|d|^2 I - d d^T).
  Eigen::Matrix3d InertiaAboutCentreOfMass() const;
  /// The CoM feature of Eq. 8 for each axis: the edge is split by the CoM into two segments,
  /// lambda = shorter / longer, in [0, 1]; 1 when the CoM is at the centre. Only lambda_x is
  /// used by the paper.
  Eigen::Vector3d ComFeature() const;

  bool operator==(const ObjectDescription& other) const = default;
};

/// Checks a description: sizes > 0 (and <= 2 m, sizes are in metres), masses, friction in
/// [0, 2], stiffness > 0, damping >= 0, colour in [0, 1], every insert inside the outer box and
/// no two inserts overlapping, total mass > 0. Throws Error(kInvalidArgument) whose message
/// starts with the field path under `context` ("object.inserts.lead.size[2] = 0 must be > 0").
void ValidateObjectDescription(const ObjectDescription& description,
                               std::string_view context = "object");

// ---------------------------------------------------------------------------------------------
// Parsing.

/// Reads a description from a Value dict. Fields (all SI):
///   name             text, optional ("object")
///   source, note     text, optional
///   size             3 numbers (tensor of any numeric dtype), required: [length, width, height]
///   shell_mass       number, required
///   inserts          dict of inserts, optional; each key names one insert:
///                      centre  3 numbers, required
///                      size    3 numbers, required
///                      mass    number, required
///                      note    text, optional
///   stiffness_class  "-", "+" or "++", optional
///   texture_class    "-", "+" or "++", optional
///   com_class        "0", "+" or "++", optional (a label only; the CoM comes from the inserts)
///   friction          number, optional: overrides texture_class's value
///   contact_stiffness number, optional: overrides stiffness_class's value
///   contact_damping   number, optional: overrides stiffness_class's value
///   rgba             4 numbers, optional
/// friction needs friction or texture_class; stiffness and damping need their number or
/// stiffness_class. Unknown field names are refused. Integers are accepted for numbers.
/// Throws Error(kInvalidArgument) naming the field path under `context` and the bad value:
/// "object.size[1] = -0.02 must be > 0", "object.inserts[0].mass: expected a number, got text".
/// Insert keys that are all digits print as an index (inserts[0]); others as a field
/// (inserts.lead).
ObjectDescription ParseObjectDescription(const Value& value, std::string_view context = "object");

/// The description as a Value dict in the form ParseObjectDescription reads, with every number
/// explicit (friction, contact stiffness and damping included) next to the class labels, so
/// that ParseObjectDescription(ObjectDescriptionToValue(d)) == d. For env metadata and info.
Value ObjectDescriptionToValue(const ObjectDescription& description);

/// Converts JSON text to a Value: object -> dict (key order kept), string -> text, boolean ->
/// flag, integer -> integer, other number -> number, null -> none; an array of numbers -> a 1-D
/// tensor (int64 when every element is an integer, else float64, as numpy makes them), of
/// booleans -> a bool tensor, a rectangular array of such arrays -> an n-D tensor, an empty
/// array -> float64[0], an array of objects -> a dict keyed "0", "1", ... Throws
/// Error(kInvalidArgument): "<source_name>: JSON parse error at line L, column C: ..." for bad
/// syntax (L, C: 1-based, the last character the parser read, i.e. the end of the offending
/// token), "<source_name>: <root_path>.<path>: ..." for arrays that mix kinds.
Value JsonTextToValue(std::string_view json_text, std::string_view source_name,
                      std::string_view root_path = "");

/// JsonTextToValue, then ParseObjectDescription with context "object"; every error message is
/// prefixed with "<source_name>: ".
ObjectDescription ParseObjectJson(std::string_view json_text, std::string_view source_name);

/// Reads a JSON file and parses it as above; errors name the file. A file that cannot be read
/// throws Error(kNotFound).
ObjectDescription LoadObjectFile(const std::filesystem::path& path);

// ---------------------------------------------------------------------------------------------
// The catalogue (assets/tactile/objects/<name>.json).

/// The assets folder compiled in: LIFTGYM_ASSETS_DIR when the build defines it for
/// object_description.cc, else "assets" (relative to the working directory).
std::filesystem::path DefaultAssetsDir();

/// Names of the catalogue objects: "object01" .. "object12" (Fig. 4, lambda_x of Table I) and
/// "tableII_a", "tableII_b", "tableII_c" (Fig. 7, lambda_x of Table II).
const std::vector<std::string>& BuiltinObjectNames();

/// <assets_dir>/tactile/objects/<name>.json
std::filesystem::path BuiltinObjectPath(std::string_view name,
                                        const std::filesystem::path& assets_dir = DefaultAssetsDir());

/// Loads a catalogue object. An unknown name throws Error(kInvalidArgument) listing the known
/// names; a missing file Error(kNotFound) with its path.
ObjectDescription LoadBuiltinObject(std::string_view name,
                                    const std::filesystem::path& assets_dir = DefaultAssetsDir());

/// Reads an env option that selects the object: a text names a catalogue object ("object03"),
/// a dict is an inline description. `context` names the option in messages ("object").
ObjectDescription ObjectFromOption(const Value& option, std::string_view context = "object",
                                   const std::filesystem::path& assets_dir = DefaultAssetsDir());

}  // namespace liftgym::tactile
