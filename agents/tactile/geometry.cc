#include "tactile/geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "liftgym/env/tensor.h"

namespace liftgym::agents {
namespace {

constexpr double kPi = std::numbers::pi;

struct Xy {
  double x = 0.0, y = 0.0;
};

double Dot(const Xy& a, const Xy& b) { return a.x * b.x + a.y * b.y; }
Xy Horizontal(const Point3& p) { return {p.x, p.y}; }

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Xy Mean(const std::vector<Xy>& ps) {
  Xy m;
  for (const Xy& p : ps) {
    m.x += p.x / static_cast<double>(ps.size());
    m.y += p.y / static_cast<double>(ps.size());
  }
  return m;
}

// The common direction of parallel lines through several point groups: the principal axis of
// the pooled scatter about each group's own mean (a total-least-squares fit with one shared
// slope). Empty when the points spread less than 1 mm along any direction.
std::optional<Xy> CommonDirection(const std::vector<std::vector<Xy>>& groups) {
  double sxx = 0, sxy = 0, syy = 0;
  for (const auto& g : groups) {
    if (g.empty()) continue;
    const Xy m = Mean(g);
    for (const Xy& p : g) {
      sxx += (p.x - m.x) * (p.x - m.x);
      sxy += (p.x - m.x) * (p.y - m.y);
      syy += (p.y - m.y) * (p.y - m.y);
    }
  }
  // Largest eigenvalue of the 2x2 scatter: the spread along the fitted direction.
  const double half_trace = 0.5 * (sxx + syy);
  const double disc = std::sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
  if (half_trace + disc < 1e-6) return std::nullopt;  // (1 mm)^2
  const double phi = 0.5 * std::atan2(2 * sxy, sxx - syy);
  return Xy{std::cos(phi), std::sin(phi)};
}

}  // namespace

double NormalizeAxisAngle(double theta) {
  double t = std::remainder(theta, kPi);  // (-pi/2, pi/2]
  if (t > kPi / 2) t -= kPi;
  return t;
}

CuboidEstimate EstimateCuboid(const TouchPoints& points) {
  CuboidEstimate out;
  std::vector<std::vector<Xy>> faces(2);
  for (const Point3& p : points.side_a_contacts) faces[0].push_back(Horizontal(p));
  for (const Point3& p : points.side_b_contacts) faces[1].push_back(Horizontal(p));
  if (faces[0].empty() || faces[1].empty()) {
    out.failure = "need contacts on both side faces";
    return out;
  }
  if (points.end_separate_points.size() < 2) {
    out.failure = "need separate points on both end edges";
    return out;
  }
  if (points.top_separate_points.empty()) {
    out.failure = "need a separate point on a top edge";
    return out;
  }

  // Fit, then drop the worst contact while it lies off its face by more than kOutlierDistance
  // and its face keeps two points (a cuboid's faces are planes; a stray point is a slip of the
  // object or a touch of something else).
  Xy u, n;
  std::array<double, 2> offset{};
  for (;;) {
    const std::optional<Xy> dir = CommonDirection(faces);
    if (!dir) {
      out.failure = "side contacts do not spread along the faces (need two >= 1 mm apart)";
      return out;
    }
    u = *dir;
    n = {-u.y, u.x};
    for (std::size_t f = 0; f < 2; ++f) {
      offset[f] = 0;
      for (const Xy& p : faces[f]) offset[f] += Dot(p, n) / static_cast<double>(faces[f].size());
    }
    double worst = 0;
    std::size_t worst_face = 0, worst_index = 0;
    for (std::size_t f = 0; f < 2; ++f) {
      for (std::size_t i = 0; i < faces[f].size(); ++i) {
        const double r = std::abs(Dot(faces[f][i], n) - offset[f]);
        if (r > worst) {
          worst = r;
          worst_face = f;
          worst_index = i;
        }
      }
    }
    out.max_face_residual = worst;
    if (worst <= kOutlierDistance || faces[worst_face].size() <= 2) break;
    faces[worst_face].erase(faces[worst_face].begin() + static_cast<std::ptrdiff_t>(worst_index));
    ++out.rejected_contacts;
  }

  // Ends: the separate points either side of the middle of the side contacts.
  double s_mid = 0;
  std::size_t count = 0;
  for (const auto& g : faces) {
    for (const Xy& p : g) {
      s_mid += Dot(p, u);
      ++count;
    }
  }
  s_mid /= static_cast<double>(count);
  std::vector<double> minus_end, plus_end;
  for (const Point3& p : points.end_separate_points) {
    const double s = Dot(Horizontal(p), u);
    (s < s_mid ? minus_end : plus_end).push_back(s);
  }
  if (minus_end.empty() || plus_end.empty()) {
    out.failure = "end separate points found at one end only";
    return out;
  }
  const double s_min = Median(minus_end), s_max = Median(plus_end);
  const double t_min = std::min(offset[0], offset[1]), t_max = std::max(offset[0], offset[1]);
  std::vector<double> tops;
  for (const Point3& p : points.top_separate_points) tops.push_back(p.z);
  const double top = Median(tops);

  const double extent_u = s_max - s_min, extent_n = t_max - t_min;
  out.height = top - points.table_z;
  if (extent_u <= 0 || extent_n <= 0 || out.height <= 0) {
    out.failure = "degenerate box (non-positive extent)";
    return out;
  }
  // Centre of the rectangle in (u, n) coordinates, back to world xy.
  const double sc = 0.5 * (s_min + s_max), tc = 0.5 * (t_min + t_max);
  out.x_o = sc * u.x + tc * n.x;
  out.y_o = sc * u.y + tc * n.y;
  Xy axis = u;
  out.length = extent_u;
  out.width = extent_n;
  if (extent_n > extent_u) {  // the main axis is the longest horizontal extent
    axis = n;
    std::swap(out.length, out.width);
  }
  out.theta = NormalizeAxisAngle(std::atan2(axis.y, axis.x));
  out.axis_x = std::cos(out.theta);
  out.axis_y = std::sin(out.theta);
  out.centroid = {out.x_o, out.y_o, points.table_z + out.height / 2};

  const Xy a{out.axis_x, out.axis_y}, left{-out.axis_y, out.axis_x};
  const double hl = out.length / 2, hw = out.width / 2;
  const std::array<std::pair<double, double>, 4> corners = {{{-hl, -hw}, {hl, -hw}, {hl, hw}, {-hl, hw}}};
  for (std::size_t k = 0; k < 8; ++k) {
    const auto [sl, sw] = corners[k % 4];
    out.vertices[k] = {out.x_o + sl * a.x + sw * left.x, out.y_o + sl * a.y + sw * left.y,
                       k < 4 ? points.table_z : top};
  }
  out.valid = true;
  return out;
}

WorkspacePrior PriorFromMetadata(const Value& metadata) {
  WorkspacePrior p;
  if (!metadata.is_dict()) return p;
  auto pair = [&](const char* key, double& lo, double& hi) {
    if (const Value* v = metadata.Find(key); v && v->is_tensor()) {
      const auto xs = v->tensor().ToDoubles();
      if (xs.size() == 2) {
        lo = xs[0];
        hi = xs[1];
      }
    }
  };
  pair("object_x_range_m", p.object_x_min, p.object_x_max);
  pair("object_y_range_m", p.object_y_min, p.object_y_max);
  double tlo = -p.object_theta_max, thi = p.object_theta_max;
  pair("object_theta_range_rad", tlo, thi);
  p.object_theta_max = std::max(std::abs(tlo), std::abs(thi));
  if (const Value* v = metadata.Find("workspace_min_max_m"); v && v->is_tensor()) {
    const auto xs = v->tensor().ToDoubles();
    if (xs.size() == 6) std::copy(xs.begin(), xs.end(), p.workspace.begin());
  }
  if (const Value* v = metadata.Find("table_height_m"); v && (v->kind() == Value::Kind::kNumber || v->kind() == Value::Kind::kInteger)) p.table_z = v->number();
  return p;
}

namespace {

// One primitive's observed result.
struct Touch {
  int outcome = 1;  // 0 done, 1 no contact, 2 unreachable, 3 slip
  Point3 point;
  double duration_s = 0.0;
};

// Drives the env through probe and slide actions, keeping count and time.
class Explorer {
 public:
  Explorer(Env& env, const WorkspacePrior& prior, const ExplorationConfig& config, ExplorationLog& log)
      : env_(env), prior_(prior), config_(config), log_(log) {}

  // A guarded probe from `start` along `dir` (horizontal).
  Touch Probe(Point3 start, Point3 dir, double travel, double speed) {
    ++log_.probes;
    last_ = start;
    return Run(0, ProbeParams(start, dir, travel, speed), {0, 0, 1, 0.01, 0.02});
  }
  // A slide from the last probe's contact.
  Touch Slide(Point3 dir, double travel, double speed) {
    ++log_.slides;
    return Run(1, ProbeParams({0.75, 0, 0.1}, {0, 0, 1}, 0, 0.01), {dir.x, dir.y, dir.z, travel, speed});
  }
  // A free move of the exploratory vertex to `at`, dome facing `facing`: a probe with no travel.
  Touch Via(Point3 at, Point3 facing) {
    ++log_.moves;
    last_ = at;
    return Run(0, ProbeParams(at, facing, 0.0, 0.02), {0, 0, 1, 0.01, 0.02});
  }
  /// Where the exploratory vertex was last sent or touched.
  const Point3& last() const { return last_; }

 private:
  std::vector<double> ProbeParams(Point3 start, Point3 dir, double travel, double speed) const {
    const auto& w = prior_.workspace;
    start.x = std::clamp(start.x, w[0], w[3]);
    start.y = std::clamp(start.y, w[1], w[4]);
    start.z = std::clamp(start.z, w[2], w[5]);
    return {start.x, start.y, start.z, dir.x, dir.y, dir.z, std::clamp(travel, 0.0, 0.3),
            std::clamp(speed, 0.005, 0.1)};
  }

  Touch Run(int primitive, const std::vector<double>& probe, const std::vector<double>& slide) {
    Value a = Value::Dict();
    a.Set("primitive", Value::Integer(primitive));
    a.Set("probe", Value::Of(Tensor::FromValues<double>({8}, probe)));
    a.Set("slide", Value::Of(Tensor::FromValues<double>({5}, slide)));
    // Not read for probes and slides, but the action space wants every key.
    a.Set("lift", Value::Of(Tensor::FromValues<double>({7}, {0.75, 0.0, 0.0, 0.03, 0.02, 4.0, 0.03})));
    const StepResult r = env_.Step(a);
    Touch t;
    t.outcome = static_cast<int>(r.observation.At("outcome").integer());
    const auto p = r.observation.At("point").tensor().ToDoubles();
    t.point = {p[0], p[1], p[2]};
    if (const Value* d = r.info.Find("primitive_duration_s"); d && d->kind() == Value::Kind::kNumber) t.duration_s = d->number();
    if (t.outcome == 0) last_ = t.point;
    log_.sim_time_s += t.duration_s;
    if (const Value* truth = r.info.Find("ground_truth")) log_.ground_truth_after = *truth;
    return t;
  }

  Env& env_;
  const WorkspacePrior& prior_;
  const ExplorationConfig& config_;
  ExplorationLog& log_;
  Point3 last_;
};

Point3 UnitHorizontal(Point3 v) {
  const double n = std::hypot(v.x, v.y);
  return {v.x / n, v.y / n, 0.0};
}

}  // namespace

ExplorationLog ExploreCuboid(Env& env, const WorkspacePrior& prior, const ExplorationConfig& cfg) {
  ExplorationLog log;
  log.points.table_z = prior.table_z;
  Explorer ex(env, prior, cfg, log);
  auto note = [&](const std::string& s) { log.notes.push_back(s); };
  const double zp = prior.table_z + cfg.probe_height;
  double z_safe = prior.table_z + cfg.max_height;
  const double tan_max = std::tan(prior.object_theta_max);

  // --- Side A, approached from +y along -y. Two probe lines either side of the middle of the
  // x range: a bar at least ~2 x (spacing/2 + range/2) long covers both wherever it lies.
  const double xm = 0.5 * (prior.object_x_min + prior.object_x_max);
  const double x1 = xm - cfg.probe_spacing / 2;  // the second line is x1 + spacing from the contact
  // Highest and lowest y the +y face can have at x1: centre range, the lean of the axis over
  // the distance from the centre, and half the widest object across the lean.
  const double lean = std::max(std::abs(x1 - prior.object_x_min), std::abs(x1 - prior.object_x_max)) * tan_max;
  const double half_w = cfg.max_width / 2 / std::cos(prior.object_theta_max);
  const double y_start = prior.object_y_max + lean + half_w + cfg.standoff;
  const double y_end = prior.object_y_min - lean;
  const Point3 minus_y{0, -1, 0};

  ex.Via({x1, y_start, z_safe}, minus_y);
  Touch c1 = ex.Probe({x1, y_start, zp}, minus_y, y_start - y_end, cfg.long_probe_speed);
  if (c1.outcome != 0) {
    note("side A: first probe found nothing at x = " + std::to_string(x1) + "; retrying at the range centre");
    ex.Via({xm, y_start, z_safe}, minus_y);
    c1 = ex.Probe({xm, y_start, zp}, minus_y, y_start - y_end, cfg.long_probe_speed);
    if (c1.outcome != 0) {
      log.estimate.failure = "no contact from the +y side";
      return log;
    }
  }
  // The long probe is fast: a cell that stops it a control cycle or two late (a real robot's
  // 8 ms) presses the dome in by speed x latency and may nudge the object. Its contact only
  // locates the face; a short, slow probe measures it where the object now is.
  if (cfg.remeasure_long_probe) {
    const Touch again = ex.Probe({c1.point.x, c1.point.y + cfg.standoff, zp}, minus_y, 2 * cfg.standoff,
                                 cfg.probe_speed);
    if (again.outcome == 0) {
      c1 = again;
    } else {
      note("side A: the slow probe after the long one found nothing; keeping the long probe's contact");
    }
  }
  const double x_second = c1.point.x + cfg.probe_spacing;
  const double dy = cfg.probe_spacing * tan_max + cfg.standoff;
  const Touch c2 = ex.Probe({x_second, c1.point.y + dy, zp}, minus_y, 2 * dy, cfg.probe_speed);
  if (c2.outcome != 0) {
    log.estimate.failure = "second probe on side A found nothing";
    return log;
  }
  log.points.side_a_contacts = {c1.point, c2.point};
  // Face direction u (toward +x) and outward normal n (toward +y, where the probes came from).
  const Point3 u = UnitHorizontal(c2.point - c1.point);
  Point3 n{-u.y, u.x, 0};
  if (n.y < 0) n = -1.0 * n;
  const Point3 minus_n = -1.0 * n;

  // Top edge: slide up from the second contact.
  if (const Touch top = ex.Slide({0, 0, 1}, cfg.max_height, cfg.slide_speed); top.outcome == 0) {
    log.points.top_separate_points.push_back(top.point);
    z_safe = top.point.z + cfg.clearance;
  } else {
    note("side A: upward slide did not separate");
  }

  // End edges of side A: probe along -n at each line, slide along the face to each end.
  auto end_slide = [&](const Point3& near, const Point3& into, const Point3& along,
                       std::vector<Point3>& face, const char* what) {
    const Point3 start = near - cfg.standoff * into;
    const Touch c = ex.Probe({start.x, start.y, zp}, into, 2 * cfg.standoff + 0.01, cfg.probe_speed);
    if (c.outcome != 0) {
      note(std::string(what) + ": probe toward the face found nothing");
      return;
    }
    face.push_back(c.point);
    const Touch e = ex.Slide(along, cfg.max_slide, cfg.slide_speed);
    if (e.outcome == 0) {
      log.points.end_separate_points.push_back(e.point);
      // Back straight off the face before the next free move, which may run along it.
      const Point3 back = e.point - cfg.retreat * into;
      ex.Via(back, into);
    } else {
      note(std::string(what) + ": slide did not separate");
      ex.Via(c.point - cfg.retreat * into, into);
    }
  };
  end_slide(c2.point, minus_n, u, log.points.side_a_contacts, "side A, +end");
  end_slide(c1.point, minus_n, -1.0 * u, log.points.side_a_contacts, "side A, -end");

  // --- Side B, approached along +n from beyond the widest object. Cross over at a safe height,
  // turning the dome around above side A first.
  const Point3 b1_start = c1.point - (cfg.max_width + cfg.standoff) * n;
  const Point3 here = log.points.end_separate_points.empty() ? c1.point : log.points.end_separate_points.back();
  const Point3 above_a = here + cfg.retreat * n;
  // Half turns go in two quarter turns: the palm's slerp between opposite orientations has no
  // defined axis and may tip the palm over instead of turning it about the vertical.
  ex.Via({above_a.x, above_a.y, z_safe}, minus_n);
  ex.Via({above_a.x, above_a.y, z_safe}, u);
  ex.Via({above_a.x, above_a.y, z_safe}, n);
  ex.Via({b1_start.x, b1_start.y, z_safe}, n);
  const Touch d1 = ex.Probe({b1_start.x, b1_start.y, zp}, n, cfg.max_width + 2 * cfg.standoff, cfg.probe_speed);
  if (d1.outcome != 0) {
    log.estimate.failure = "no contact on side B";
    return log;
  }
  log.points.side_b_contacts.push_back(d1.point);
  if (const Touch e = ex.Slide(-1.0 * u, cfg.max_slide, cfg.slide_speed); e.outcome == 0) {
    log.points.end_separate_points.push_back(e.point);
    ex.Via(e.point - cfg.retreat * n, n);
  } else {
    note("side B, -end: slide did not separate");
    ex.Via(d1.point - cfg.retreat * n, n);
  }
  // Side B's line: through d1, parallel to side A (a cuboid).
  const double spacing_along = (c2.point.x - c1.point.x) * u.x + (c2.point.y - c1.point.y) * u.y;
  const Point3 b2 = d1.point + spacing_along * u;
  end_slide(b2, n, u, log.points.side_b_contacts, "side B, +end");
  // Top edge of side B: a probe at the middle, then slide up.
  const Point3 b3 = d1.point + 0.5 * spacing_along * u - cfg.standoff * n;
  if (const Touch d3 = ex.Probe({b3.x, b3.y, zp}, n, 2 * cfg.standoff + 0.01, cfg.probe_speed); d3.outcome == 0) {
    log.points.side_b_contacts.push_back(d3.point);
    if (const Touch top = ex.Slide({0, 0, 1}, cfg.max_height, cfg.slide_speed); top.outcome == 0) {
      log.points.top_separate_points.push_back(top.point);
      const Point3 away = top.point - cfg.retreat * n;
      ex.Via({away.x, away.y, top.point.z + cfg.clearance}, n);
    } else {
      note("side B: upward slide did not separate");
      ex.Via({d3.point.x - cfg.retreat * n.x, d3.point.y - cfg.retreat * n.y, z_safe}, n);
    }
  } else {
    note("side B: middle probe found nothing");
  }
  // Park high, straight up from wherever the last retreat left the finger.
  // Then face the way the pinch grasp faces finger A (-n, as on side A: the lift's palm-down
  // pose puts B along +axis), turning in quarter turns, so that the lift's own move to the grasp
  // needs no half turn.
  const Point3 park{ex.last().x, ex.last().y, prior.table_z + cfg.park_height};
  ex.Via(park, n);
  ex.Via(park, u);
  ex.Via(park, minus_n);
  log.estimate = EstimateCuboid(log.points);
  return log;
}

}  // namespace liftgym::agents
