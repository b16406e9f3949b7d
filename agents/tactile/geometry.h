// Geometry of a cuboid from touch, after Sec. III-A of Yao, Kaboli, Cheng, "Tactile-based Object
// Center of Mass Exploration and Discrimination" (shared/papers/tactile-com-exploration.md).
//
// Two parts:
//  - EstimateCuboid: pure geometry. From contact points on two opposite vertical side faces and
//    separate points on the end (vertical) edges and the top edges, the 8 vertices, centroid,
//    location (x_o, y_o), main axis, orientation theta in [-pi/2, pi/2] against world +x, and the
//    length, width and height. Unit-tested on hand-made point sets (tests/agents/geometry_test.cc).
//  - ExploreCuboid: drives a TactileProbe-v0 env (probe and slide primitives only) to collect those
//    points. It reads only observations and the env spec's workspace metadata, never the
//    ground truth, so it runs unchanged against the hardware bridge.
//
// World frame, SI units (m, rad). Table top is the reference plane.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "liftgym/env/env.h"

namespace liftgym::agents {

/// A point or vector in the world frame (m).
struct Point3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

inline Point3 operator+(const Point3& a, const Point3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Point3 operator-(const Point3& a, const Point3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Point3 operator*(double k, const Point3& a) { return {k * a.x, k * a.y, k * a.z}; }

/// Everything the exploration touched, sorted by what each point lies on.
struct TouchPoints {
  /// Contact points on one long vertical side face (at least one of the two faces needs two).
  std::vector<Point3> side_a_contacts;
  /// Contact points on the opposite side face.
  std::vector<Point3> side_b_contacts;
  /// Separate points from horizontal slides along a side face: they lie on the vertical end
  /// edges, at either end (which end is told apart by position along the faces).
  std::vector<Point3> end_separate_points;
  /// Separate points from upward slides: they lie on the top edges.
  std::vector<Point3> top_separate_points;
  double table_z = 0.0;  ///< the reference plane (bottom face)
};

/// The estimated cuboid.
struct CuboidEstimate {
  bool valid = false;
  std::string failure;  ///< why not valid
  /// Bottom four then top four, counter-clockwise seen from above, starting at the
  /// (-axis, -normal) corner.
  std::array<Point3, 8> vertices{};
  Point3 centroid;             ///< mean of the vertices
  double x_o = 0.0, y_o = 0.0;  ///< location: the centroid projected on the table
  double theta = 0.0;           ///< main axis against world +x, in [-pi/2, pi/2]
  double axis_x = 1.0, axis_y = 0.0;  ///< unit main axis, (cos theta, sin theta)
  double length = 0.0;  ///< along the main axis (the longest horizontal extent)
  double width = 0.0;   ///< horizontal, across the main axis
  double height = 0.0;  ///< above the table
  /// Largest distance of a kept side contact from its fitted face (m): how planar the data were.
  double max_face_residual = 0.0;
  int rejected_contacts = 0;  ///< contacts dropped as outliers (> kOutlierDistance off the face)

  /// World xy of the point at signed distance s (m) from the centroid along the main axis.
  Point3 AlongAxis(double s) const { return {x_o + s * axis_x, y_o + s * axis_y, centroid.z}; }
  /// Signed distance of a world point's projection along the main axis from the centroid.
  double AxisCoordinate(const Point3& p) const { return (p.x - x_o) * axis_x + (p.y - y_o) * axis_y; }
};

/// A contact further than this from the face fitted through the others is dropped (m).
inline constexpr double kOutlierDistance = 0.002;

/// Wraps an axis angle (a line's direction, defined modulo pi) into [-pi/2, pi/2].
double NormalizeAxisAngle(double theta);

/// Fits the cuboid. The two side faces are taken parallel (a cuboid) and vertical: their common
/// horizontal direction comes from the pooled scatter of both faces' contacts about each face's
/// mean. The end edges are perpendicular to that direction, split into the two ends about the
/// middle of the side contacts; the top is the mean height of the top separate points. Needs two
/// horizontally distinct contacts on at least one face, one on the other, one separate point on
/// each end and one top point; otherwise valid is false and failure says what is missing.
CuboidEstimate EstimateCuboid(const TouchPoints& points);

/// Where the object may be, from the env spec's metadata (TactileProbe-v0 publishes it).
struct WorkspacePrior {
  double object_x_min = 0.70, object_x_max = 0.80;
  double object_y_min = -0.08, object_y_max = 0.08;
  double object_theta_max = 0.35;  ///< |theta| bound of the main axis (rad)
  std::array<double, 6> workspace{0.40, -0.50, 0.0, 1.10, 0.50, 0.45};  ///< min xyz, max xyz
  double table_z = 0.0;
};

/// Reads the prior from spec metadata; keeps the defaults for keys that are missing.
WorkspacePrior PriorFromMetadata(const Value& metadata);

/// Speeds, heights and bounds of the exploration, chosen (the paper gives none).
struct ExplorationConfig {
  double probe_height = 0.02;        ///< z of the side probes' vertex (m): low on the faces
  double long_probe_speed = 0.04;    ///< m/s for the first probe, which crosses the whole range
  double probe_speed = 0.02;         ///< m/s for the short probes
  /// Probe the long probe's contact again, slowly: the long probe may have nudged the object.
  bool remeasure_long_probe = true;
  double slide_speed = 0.04;         ///< m/s
  double probe_spacing = 0.08;       ///< m between the two probe lines along world x
  double standoff = 0.015;           ///< m outside an expected face where short probes start
  double max_width = 0.08;           ///< m, the widest object the exploration expects
  double max_height = 0.2;           ///< m, how far the upward slides may travel
  double max_slide = 0.3;            ///< m, the longest slide along a face
  double retreat = 0.03;             ///< m backed off a face after a slide, before moving on
  double clearance = 0.05;           ///< m above the top when crossing over the object
  /// m above the table where the exploration parks the finger at the end: the lift that follows
  /// switches the fingers to pinch and turns the palm on its way to the grasp, which low down
  /// sweeps the fingers through the object (seen: object01 seed 2 knocked off the table).
  double park_height = 0.30;
};

/// What the exploration did and found.
struct ExplorationLog {
  TouchPoints points;
  CuboidEstimate estimate;
  int probes = 0;     ///< probes that were meant to touch
  int slides = 0;
  int moves = 0;      ///< free moves (zero-travel probes used as via points)
  double sim_time_s = 0.0;  ///< simulated (or hardware) time the exploration took
  std::vector<std::string> notes;  ///< misses and retries, for the results file
  /// info["ground_truth"] of the exploration's last step (empty when the env gives none). Set
  /// aside for scoring against where the object is now; the agent never decides on it.
  Value ground_truth_after;
};

/// Explores the object on a TactileProbe-v0 env that has just been reset: two probes from the
/// +y side along -y give the first side face, an upward slide its top edge, two probes along the
/// face normal and slides both ways its end edges; then the same from the -y side (three probes
/// along the normal, slides to both ends and up). Free moves go through via points (a probe with
/// zero travel) so that the finger never crosses the object low. Throws liftgym::Error only for
/// transport errors; a geometric failure is reported in estimate.valid / failure.
ExplorationLog ExploreCuboid(Env& env, const WorkspacePrior& prior, const ExplorationConfig& config = {});

}  // namespace liftgym::agents
