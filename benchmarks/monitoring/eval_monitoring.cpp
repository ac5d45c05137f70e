// eval_monitoring: the workspace monitor's conservativeness and the price of safety over many
// randomized simulated scenes (tests/monitoring/random_scenes.hpp describes scenes and checks).
//
//   eval_monitoring [--seeds N] [--first S] [--json FILE]
//
// For every scene: violations (truly occupied voxels labelled free; must be 0), the largest
// excess of the monitor's per-link distance over the true distance (bound: one voxel diagonal),
// and the price of safety: the fraction of the truly free voxels labelled occupied, occluded or
// unknown, over the whole monitored volume and over what a free-space sensor had in view.
// Prints one table per scene family and overall; exits with status 1 if any check failed.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "monitoring/random_scenes.hpp"

namespace {

using safemanip::testing::SceneEvaluation;
using safemanip::testing::SceneFamily;

struct Summary {
  std::string name;
  int scenes = 0;
  int failed_updates = 0;
  std::size_t violations = 0;
  int scenes_with_violations = 0;
  int distance_failures = 0;
  int distance_checks = 0, distance_checks_unknown = 0;
  double max_excess = -1e300, max_excess_unknown = -1e300;
  std::vector<double> price, price_view, occupied, occluded, unknown, unknown_shadow;
  std::vector<double> unknown_fraction, seconds;

  void add(const SceneEvaluation& ev, double secs) {
    ++scenes;
    seconds.push_back(secs);
    if (ev.update_status != safemanip::Status::kSuccess) {
      ++failed_updates;
      return;
    }
    violations += ev.violations;
    scenes_with_violations += ev.violations > 0 ? 1 : 0;
    distance_failures += static_cast<int>(ev.distance_reports.size());
    distance_checks += ev.links_checked;
    distance_checks_unknown += ev.links_checked_unknown;
    max_excess = std::max(max_excess, ev.max_excess);
    max_excess_unknown = std::max(max_excess_unknown, ev.max_excess_unknown);
    price.push_back(ev.priceOfSafety());
    price_view.push_back(ev.priceOfSafetyInView());
    occupied.push_back(ev.fraction(ev.free_occupied, ev.truly_free));
    occluded.push_back(ev.fraction(ev.free_occluded, ev.truly_free));
    unknown.push_back(ev.fraction(ev.free_unknown, ev.truly_free));
    unknown_shadow.push_back(ev.fraction(ev.free_unknown_shadow, ev.truly_free));
    unknown_fraction.push_back(ev.unknown_fraction);
  }
};

double mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(k, v.size() - 1)];
}

void printRow(const Summary& s) {
  std::printf("%-9s %6d %5zu %6d %6d %9.4f %9.4f %6.3f %6.3f %6.3f %6.3f %7.4f %7.4f %6.3f %6.3f %6.2f\n",
              s.name.c_str(), s.scenes, s.violations, s.scenes_with_violations,
              s.distance_failures, s.max_excess, s.max_excess_unknown, mean(s.price),
              percentile(s.price, 0.95), mean(s.price_view), percentile(s.price_view, 0.95),
              mean(s.occupied), mean(s.occluded), mean(s.unknown), mean(s.unknown_shadow),
              mean(s.seconds));
}

void jsonSummary(std::ofstream& o, const Summary& s) {
  o << "    \"" << s.name << "\": {\"scenes\": " << s.scenes
    << ", \"failed_updates\": " << s.failed_updates << ", \"violations\": " << s.violations
    << ", \"scenes_with_violations\": " << s.scenes_with_violations
    << ", \"distance_failures\": " << s.distance_failures
    << ", \"distance_checks\": " << s.distance_checks
    << ", \"distance_checks_unknown\": " << s.distance_checks_unknown
    << ", \"distance_excess_max_m\": " << s.max_excess
    << ", \"distance_excess_unknown_max_m\": " << s.max_excess_unknown
    << ", \"price_of_safety_mean\": " << mean(s.price)
    << ", \"price_of_safety_p95\": " << percentile(s.price, 0.95)
    << ", \"price_of_safety_in_view_mean\": " << mean(s.price_view)
    << ", \"price_of_safety_in_view_p95\": " << percentile(s.price_view, 0.95)
    << ", \"free_as_occupied_mean\": " << mean(s.occupied)
    << ", \"free_as_occluded_mean\": " << mean(s.occluded)
    << ", \"free_as_unknown_mean\": " << mean(s.unknown)
    << ", \"free_as_unknown_robot_shadow_mean\": " << mean(s.unknown_shadow)
    << ", \"unknown_fraction_mean\": " << mean(s.unknown_fraction)
    << ", \"seconds_per_scene_mean\": " << mean(s.seconds) << "}";
}

int usage() {
  std::fprintf(stderr, "usage: eval_monitoring [--seeds N] [--first S] [--json FILE]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 200;
  long long first = 0;
  std::string json;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (a == "--first" && i + 1 < argc) {
      first = std::atoll(argv[++i]);
    } else if (a == "--json" && i + 1 < argc) {
      json = argv[++i];
    } else {
      return usage();
    }
  }
  if (seeds <= 0 || first < 0) return usage();

  const safemanip::testing::RandomSceneGenerator generator;
  std::vector<Summary> families(safemanip::testing::kNumSceneFamilies);
  for (int f = 0; f < safemanip::testing::kNumSceneFamilies; ++f) {
    families[static_cast<std::size_t>(f)].name = toString(static_cast<SceneFamily>(f));
  }
  Summary all, aligned, rotated;
  all.name = "all";
  aligned.name = "aligned";
  rotated.name = "rotated";
  std::vector<std::string> reports;
  for (int i = 0; i < seeds; ++i) {
    const std::uint64_t seed = static_cast<std::uint64_t>(first + i);
    const auto t0 = std::chrono::steady_clock::now();
    safemanip::testing::RandomScene rs = generator.generate(seed);
    const SceneEvaluation ev = safemanip::testing::evaluateScene(rs, 3);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    families[static_cast<std::size_t>(rs.family)].add(ev, secs);
    all.add(ev, secs);
    (rs.aligned_base ? aligned : rotated).add(ev, secs);
    if (ev.update_status != safemanip::Status::kSuccess) {
      reports.push_back("seed " + std::to_string(seed) + ": update failed");
    }
    for (const std::string& r : ev.violation_reports) reports.push_back(r);
    for (const std::string& r : ev.distance_reports) reports.push_back(r);
    if ((i + 1) % 20 == 0) std::fprintf(stderr, "%d / %d scenes\n", i + 1, seeds);
  }

  std::printf("Monitoring conservativeness over %d random scenes (seeds %lld..%lld), 5 cm voxels, "
              "distance bound one voxel diagonal %.4f m\n",
              seeds, first, first + seeds - 1, std::sqrt(3.0) * 0.05);
  std::printf("price = truly free voxels not labelled free / truly free voxels (whole volume; "
              "'view': within a free-space sensor's field of view)\n");
  std::printf("%-9s %6s %5s %6s %6s %9s %9s %6s %6s %6s %6s %7s %7s %6s %6s %6s\n", "family",
              "scenes", "viol", "vscn", "dfail", "dexc[m]", "dexcU[m]", "price", "p95", "view",
              "vp95", "occ", "occl", "unkn", "shadw", "s/scn");
  for (const Summary& s : families) printRow(s);
  printRow(aligned);
  printRow(rotated);
  printRow(all);
  for (const std::string& r : reports) std::printf("FAIL %s\n", r.c_str());

  if (!json.empty()) {
    std::ofstream o(json);
    if (!o) {
      std::fprintf(stderr, "cannot write %s\n", json.c_str());
      return 2;
    }
    o << "{\n  \"seeds\": " << seeds << ",\n  \"first_seed\": " << first
      << ",\n  \"resolution_m\": 0.05,\n  \"summaries\": {\n";
    for (const Summary& s : families) {
      jsonSummary(o, s);
      o << ",\n";
    }
    jsonSummary(o, aligned);
    o << ",\n";
    jsonSummary(o, rotated);
    o << ",\n";
    jsonSummary(o, all);
    o << "\n  },\n  \"failures\": [";
    for (std::size_t i = 0; i < reports.size(); ++i) {
      std::string r;
      for (char c : reports[i]) {
        if (c == '"' || c == '\\') r += '\\';
        r += c;
      }
      o << (i ? ",\n    \"" : "\n    \"") << r << "\"";
    }
    o << "\n  ]\n}\n";
  }
  const bool ok = all.violations == 0 && all.distance_failures == 0 && all.failed_updates == 0;
  return ok ? 0 : 1;
}
