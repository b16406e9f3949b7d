// tactile_com_agent: the tactile centre-of-mass explorer of Yao, Kaboli, Cheng, "Tactile-based
// Object Center of Mass Exploration and Discrimination" (shared/papers/tactile-com-exploration.md),
// as a client of a liftgym server (the simulator or, unchanged, the hardware bridge).
//
// Per object and seed: make TactileProbe-v0 with the object, reset with the seed, explore the
// cuboid by probes and slides (agents/tactile/geometry.h), search the CoM along the main axis by
// lifting (agents/tactile/com_search.h: the paper's bisection and/or the statics jump), compute
// lambda_x (Eq. 8), then score against info["ground_truth"], which the agent itself never reads.
//
//   tactile_com_agent --object object01 --seeds 3 --strategy both --out results.json
//   tactile_com_agent --table --seeds 3 --jobs 2 --out table1.json      (Table I, 12 objects)
//   tactile_com_agent --table2 --trials 20 --jobs 2 --out table2.json   (Table II, clustering)

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "tactile/com_search.h"
#include "tactile/discrimination.h"
#include "tactile/results.h"

namespace {

using namespace liftgym::agents;

// Table I of the paper, objects 1..12, and Table II, objects a..c.
constexpr double kPaperTableI[12] = {0.784, 0.865, 0.897, 0.579, 0.600, 0.428,
                                     0.998, 0.291, 0.833, 0.909, 0.218, 0.769};
constexpr double kPaperTableII[3] = {0.927, 0.784, 0.346};
constexpr double kKdeBandwidth = 0.025;  // the paper's

struct Options {
  std::string endpoint = "tcp://127.0.0.1:5555";
  std::string object = "object01";
  int seeds = 1;
  int first_seed = 1;
  std::vector<Strategy> strategies = {Strategy::kBisection, Strategy::kStatics};
  std::string out;
  bool table = false;
  bool table2 = false;
  int trials = 20;
  int jobs = 2;
};

void Usage() {
  std::printf(
      "usage: tactile_com_agent [--endpoint E] [--object NAME] [--seeds N] [--first-seed S]\n"
      "                         [--strategy bisection|statics|both] [--out results.json]\n"
      "                         [--table] [--table2 [--trials T]] [--jobs J]\n"
      "Explores a cuboid by touch, searches its centre of mass by lifting and prints lambda_x.\n"
      "  --endpoint E   server (default tcp://127.0.0.1:5555; 'local' runs in-process)\n"
      "  --object NAME  catalogue object (default object01)\n"
      "  --seeds N      reset seeds first-seed .. first-seed + N - 1 (default 1)\n"
      "  --strategy S   bisection (the paper's), statics (one-lift estimate), both (default)\n"
      "  --out PATH     write the results JSON\n"
      "  --table        Table I: object01..object12 over the seeds, paper next to ours\n"
      "  --table2       Table II: tableII_a/b/c x trials, lambda_x, KDE clustering, ARI\n"
      "  --trials T     trials per Table II object (default 20)\n"
      "  --jobs J       parallel workers, one connection and env each (default 2)\n");
}

int ParseInt(std::string_view flag, const char* text, int lo, int hi) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || v < lo || v > hi) {
    std::fprintf(stderr, "tactile_com_agent: %.*s wants an integer in %d..%d, got '%s'\n",
                 static_cast<int>(flag.size()), flag.data(), lo, hi, text);
    std::exit(2);
  }
  return static_cast<int>(v);
}

Options Parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view f = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "tactile_com_agent: %s needs a value\n", argv[i]);
        std::exit(2);
      }
      return argv[++i];
    };
    if (f == "--help" || f == "-h") {
      Usage();
      std::exit(0);
    } else if (f == "--endpoint") {
      o.endpoint = value();
    } else if (f == "--object") {
      o.object = value();
    } else if (f == "--seeds") {
      o.seeds = ParseInt(f, value(), 1, 100000);
    } else if (f == "--first-seed") {
      o.first_seed = ParseInt(f, value(), 0, 1 << 30);
    } else if (f == "--strategy") {
      const std::string s = value();
      if (s == "bisection") {
        o.strategies = {Strategy::kBisection};
      } else if (s == "statics") {
        o.strategies = {Strategy::kStatics};
      } else if (s == "both") {
        o.strategies = {Strategy::kBisection, Strategy::kStatics};
      } else {
        std::fprintf(stderr, "tactile_com_agent: --strategy is bisection, statics or both\n");
        std::exit(2);
      }
    } else if (f == "--out") {
      o.out = value();
    } else if (f == "--table") {
      o.table = true;
    } else if (f == "--table2") {
      o.table2 = true;
    } else if (f == "--trials") {
      o.trials = ParseInt(f, value(), 1, 100000);
    } else if (f == "--jobs") {
      o.jobs = ParseInt(f, value(), 1, 64);
    } else {
      std::fprintf(stderr, "tactile_com_agent: unknown flag %s (see --help)\n", argv[i]);
      std::exit(2);
    }
  }
  return o;
}

// Runs the trials on `jobs` workers (each makes its own connection and env per trial) with a
// progress line on stderr. Results keep the order of `specs`.
std::vector<TrialResult> RunAll(const std::vector<TrialSpec>& specs, int jobs) {
  std::vector<TrialResult> results(specs.size());
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex print;
  auto worker = [&] {
    for (std::size_t i = next++; i < specs.size(); i = next++) {
      results[i] = RunTrial(specs[i]);
      const std::size_t n = ++done;
      const std::lock_guard<std::mutex> lock(print);
      std::string line = specs[i].object + " seed " + std::to_string(specs[i].seed);
      for (const StrategyRun& r : results[i].runs) {
        char buf[128];
        if (results[i].truth.available) {
          std::snprintf(buf, sizeof buf, "  %s lambda %.3f err %.1f mm lifts %d", StrategyName(r.strategy),
                        r.search.lambda_x, r.com_error * 1e3, r.search.LiftCount());
        } else {
          std::snprintf(buf, sizeof buf, "  %s lambda %.3f lifts %d", StrategyName(r.strategy), r.search.lambda_x,
                        r.search.LiftCount());
        }
        line += buf;
      }
      if (!results[i].error.empty()) line += "  ERROR " + results[i].error;
      std::fprintf(stderr, "[%zu/%zu] %s\n", n, specs.size(), line.c_str());
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min<int>(jobs, static_cast<int>(specs.size())); ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  return results;
}

std::vector<TrialSpec> Specs(const Options& o, const std::vector<std::string>& objects, int seeds) {
  std::vector<TrialSpec> specs;
  for (const std::string& object : objects) {
    for (int k = 0; k < seeds; ++k) {
      TrialSpec s;
      s.endpoint = o.endpoint;
      s.object = object;
      s.seed = static_cast<std::uint64_t>(o.first_seed + k);
      s.strategies = o.strategies;
      specs.push_back(s);
    }
  }
  return specs;
}

// Per object and strategy: means over the trials that produced a run.
struct Summary {
  int n = 0;
  double lambda = 0, abs_err = 0, max_err = 0, bound = 0, lifts = 0, wall = 0, sim = 0;
  int within = 0;
};

std::map<std::pair<std::string, int>, Summary> Summarise(const std::vector<TrialResult>& results) {
  std::map<std::pair<std::string, int>, Summary> out;
  for (const TrialResult& t : results) {
    for (const StrategyRun& r : t.runs) {
      Summary& s = out[{t.object, static_cast<int>(r.strategy)}];
      ++s.n;
      s.lambda += r.search.lambda_x;
      s.abs_err += r.com_error;
      s.max_err = std::max(s.max_err, r.com_error);
      s.bound = r.error_bound;
      s.lifts += r.search.LiftCount();
      s.wall += r.wall_s;
      s.sim += r.sim_s;
      s.within += r.within_bound ? 1 : 0;
    }
  }
  for (auto& [key, s] : out) {
    if (s.n == 0) continue;
    s.lambda /= s.n;
    s.abs_err /= s.n;
    s.lifts /= s.n;
    s.wall /= s.n;
    s.sim /= s.n;
  }
  return out;
}

void PrintTrials(const std::vector<TrialResult>& results) {
  for (const TrialResult& t : results) {
    if (!t.error.empty()) std::printf("%s seed %llu: error: %s\n", t.object.c_str(),
                                      static_cast<unsigned long long>(t.seed), t.error.c_str());
    for (const StrategyRun& r : t.runs) {
      const CuboidEstimate& g = r.exploration.estimate;
      if (t.truth.available) {
        std::printf("%s seed %llu %-9s: size %.1f x %.1f x %.1f mm (true %.0f x %.0f x %.0f), theta %+.4f (true %+.4f)\n",
                    t.object.c_str(), static_cast<unsigned long long>(t.seed), StrategyName(r.strategy), g.length * 1e3,
                    g.width * 1e3, g.height * 1e3, t.truth.length * 1e3, t.truth.width * 1e3, t.truth.height * 1e3,
                    g.theta, t.truth.theta);
        std::printf("    lambda_x %.3f (true %.3f), CoM error %.1f mm (bound L/64 = %.2f mm: %s), lifts %d, stop: %s%s\n",
                    r.search.lambda_x, t.truth.lambda_x, r.com_error * 1e3, r.error_bound * 1e3,
                    r.within_bound ? "within" : "OUTSIDE", r.search.LiftCount(), r.search.stop_reason.c_str(),
                    r.search.torque_condition_met ? "" : " (torque condition never met)");
      } else {
        // A hardware backend knows no truth: print what was measured, score nothing.
        std::printf("%s seed %llu %-9s: size %.1f x %.1f x %.1f mm, theta %+.4f (the backend reports no truth)\n",
                    t.object.c_str(), static_cast<unsigned long long>(t.seed), StrategyName(r.strategy), g.length * 1e3,
                    g.width * 1e3, g.height * 1e3, g.theta);
        std::printf("    lambda_x %.3f, CoM %+.1f mm from the centre along the axis, lifts %d, stop: %s%s\n",
                    r.search.lambda_x, r.search.com_position * 1e3, r.search.LiftCount(), r.search.stop_reason.c_str(),
                    r.search.torque_condition_met ? "" : " (torque condition never met)");
      }
      if (r.search.relocations > 0) std::printf("    re-located the object %d time(s) after a lift touched nothing\n", r.search.relocations);
      std::printf("    path:");
      for (const LiftRecord& l : r.search.lifts) {
        std::printf(" [%+.1f mm %.1f N %s rho %.2f]", l.position * 1e3, l.grasp_force, l.Held() ? "held" : "slip",
                    l.rho_bc.value_or(NAN));
      }
      std::printf("\n    time: %.1f s wall, %.1f s simulated (exploration %.1f s sim)\n", r.wall_s, r.sim_s,
                  r.exploration.sim_time_s);
    }
  }
}

std::string TableOne(const std::vector<TrialResult>& results, const std::vector<Strategy>& strategies, int seeds) {
  const auto sum = Summarise(results);
  std::printf("\nTable I: lambda_x over %d seed(s); |error| = |x_est - x_true| along the axis, bound L/2^6\n", seeds);
  std::printf("%-9s %6s", "object", "paper");
  for (Strategy s : strategies) std::printf(" | %-9s %6s %7s %7s %6s %5s %5s", StrategyName(s), "lambda", "|err|mm", "max mm", "L/64", "in", "lifts");
  std::printf("\n");
  std::string json = "\"table1\": [";
  for (int i = 0; i < 12; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "object%02d", i + 1);
    std::printf("%-9s %6.3f", name, kPaperTableI[i]);
    json += std::string(i ? "," : "") + "{\"object\": \"" + name + "\", \"paper_lambda_x\": " + JsonNumber(kPaperTableI[i]);
    for (Strategy s : strategies) {
      const auto it = sum.find({name, static_cast<int>(s)});
      if (it == sum.end() || it->second.n == 0) {
        std::printf(" | %-9s %6s %7s %7s %6s %5s %5s", "", "-", "-", "-", "-", "-", "-");
        continue;
      }
      const Summary& m = it->second;
      std::printf(" | %-9s %6.3f %7.1f %7.1f %6.2f %2d/%-2d %5.1f", "", m.lambda, m.abs_err * 1e3, m.max_err * 1e3,
                  m.bound * 1e3, m.within, m.n, m.lifts);
      json += std::string(", \"") + StrategyName(s) + "\": {\"lambda_x\": " + JsonNumber(m.lambda) +
              ", \"mean_abs_error\": " + JsonNumber(m.abs_err) + ", \"max_abs_error\": " + JsonNumber(m.max_err) +
              ", \"bound\": " + JsonNumber(m.bound) + ", \"within\": " + std::to_string(m.within) +
              ", \"n\": " + std::to_string(m.n) + ", \"lifts\": " + JsonNumber(m.lifts) +
              ", \"wall_s\": " + JsonNumber(m.wall) + ", \"sim_s\": " + JsonNumber(m.sim) + "}";
    }
    std::printf("\n");
    json += "}";
  }
  json += "]";
  std::printf("paper: six lifts per object (Sec. IV-A)\n");
  // Object 1's size, mean over its runs.
  double l = 0, w = 0, h = 0;
  int n = 0;
  for (const TrialResult& t : results) {
    if (t.object != "object01") continue;
    for (const StrategyRun& r : t.runs) {
      if (!r.exploration.estimate.valid) continue;
      l += r.exploration.estimate.length;
      w += r.exploration.estimate.width;
      h += r.exploration.estimate.height;
      ++n;
    }
  }
  if (n > 0) {
    std::printf("Object 1 size: ours %.1f x %.1f x %.1f mm (mean of %d explorations), true 400 x 38 x 60, paper 402 x 36 x 58\n",
                l / n * 1e3, w / n * 1e3, h / n * 1e3, n);
    json += ", \"object01_size\": [" + JsonNumber(l / n) + "," + JsonNumber(w / n) + "," + JsonNumber(h / n) + "]";
  }
  return json;
}

std::string TableTwo(const std::vector<TrialResult>& results, const std::vector<Strategy>& strategies) {
  const std::vector<std::string> objects = {"tableII_a", "tableII_b", "tableII_c"};
  std::string json = "\"table2\": {";
  bool first = true;
  for (Strategy s : strategies) {
    std::vector<double> features;
    std::vector<int> truth;
    std::vector<double> mean(3, 0.0);
    std::vector<int> count(3, 0);
    for (const TrialResult& t : results) {
      for (const StrategyRun& r : t.runs) {
        if (r.strategy != s || !r.exploration.estimate.valid) continue;
        const int label = static_cast<int>(std::find(objects.begin(), objects.end(), t.object) - objects.begin());
        if (label >= 3) continue;
        features.push_back(r.search.lambda_x);
        truth.push_back(label);
        mean[static_cast<std::size_t>(label)] += r.search.lambda_x;
        ++count[static_cast<std::size_t>(label)];
      }
    }
    std::printf("\nTable II (%s): mean lambda_x over trials\n%-10s %6s %6s %4s\n", StrategyName(s), "object", "paper", "ours", "n");
    for (std::size_t k = 0; k < 3; ++k) {
      if (count[k]) mean[k] /= count[k];
      std::printf("%-10s %6.3f %6.3f %4d\n", objects[k].c_str(), kPaperTableII[k], mean[k], count[k]);
    }
    // --- Discrimination hook (Table II / Fig. 9): the other helper's library,
    // agents/tactile/discrimination.h. KDE with the paper's bandwidth, split at the density's
    // local minima, adjusted Rand index against the true object labels.
    const KdeClustering clusters = ClusterByKde(features, kKdeBandwidth);
    const double ari = AdjustedRandIndex(truth, clusters.labels);
    std::set<int> distinct(clusters.labels.begin(), clusters.labels.end());
    std::printf("KDE (bandwidth %.3f): %zu clusters, splits at", kKdeBandwidth, distinct.size());
    for (double x : clusters.splits) std::printf(" %.3f", x);
    std::printf("; adjusted Rand index %.3f (paper: 3 clusters, 1.0)\n", ari);
    json += std::string(first ? "" : ", ") + "\"" + StrategyName(s) + "\": {\"means\": [" + JsonNumber(mean[0]) + "," +
            JsonNumber(mean[1]) + "," + JsonNumber(mean[2]) + "], \"clusters\": " + std::to_string(distinct.size()) +
            ", \"ari\": " + JsonNumber(ari) + ", \"features\": [";
    for (std::size_t k = 0; k < features.size(); ++k) json += (k ? "," : "") + JsonNumber(features[k]);
    json += "], \"truth\": [";
    for (std::size_t k = 0; k < truth.size(); ++k) json += (k ? "," : "") + std::to_string(truth[k]);
    json += "], \"labels\": [";
    for (std::size_t k = 0; k < clusters.labels.size(); ++k) json += (k ? "," : "") + std::to_string(clusters.labels[k]);
    json += "], \"splits\": [";
    for (std::size_t k = 0; k < clusters.splits.size(); ++k) json += (k ? "," : "") + JsonNumber(clusters.splits[k]);
    json += "], \"grid\": [";
    for (std::size_t k = 0; k < clusters.grid.size(); ++k) json += (k ? "," : "") + JsonNumber(clusters.grid[k]);
    json += "], \"density\": [";
    for (std::size_t k = 0; k < clusters.density.size(); ++k) json += (k ? "," : "") + JsonNumber(clusters.density[k]);
    json += "]}";
    first = false;
  }
  return json + "}";
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = Parse(argc, argv);
  std::vector<std::string> objects;
  int seeds = o.seeds;
  if (o.table2) {
    objects = {"tableII_a", "tableII_b", "tableII_c"};
    seeds = o.trials;
  } else if (o.table) {
    for (int i = 1; i <= 12; ++i) {
      char name[16];
      std::snprintf(name, sizeof name, "object%02d", i);
      objects.push_back(name);
    }
  } else {
    objects = {o.object};
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<TrialResult> results = RunAll(Specs(o, objects, seeds), o.jobs);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::string extra;
  if (o.table2) {
    extra = TableTwo(results, o.strategies);
  } else if (o.table) {
    extra = TableOne(results, o.strategies, seeds);
  } else {
    PrintTrials(results);
  }
  int errors = 0;
  for (const TrialResult& t : results) errors += t.error.empty() ? 0 : 1;
  std::printf("%zu trial(s), %d error(s), %.1f s wall with %d job(s)\n", results.size(), errors, wall, o.jobs);
  if (!o.out.empty()) {
    std::ofstream f(o.out);
    f << TrialsToJson(results, extra);
    if (!f) {
      std::fprintf(stderr, "tactile_com_agent: cannot write %s\n", o.out.c_str());
      return 2;
    }
    std::printf("wrote %s\n", o.out.c_str());
  }
  return errors == 0 ? 0 : 1;
}
