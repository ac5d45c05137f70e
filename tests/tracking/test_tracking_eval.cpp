// The tracking evaluation harness (benchmarks/tracking/tracking_eval.hpp): the seed variation,
// the static map, the scoring protocol on hand-made runs with hand-computed figures, and a short
// smoke run of the simulator and both trackers whose JSON is parsed back.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "safemanip/core/error.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/sim/scene.hpp"
#include "tracking/tracking_eval.hpp"

namespace {

using namespace safemanip;
using namespace safemanip::eval;

// ---- a minimal JSON reader (objects, arrays, numbers, strings, true / false / null) ---------

struct Json {
  enum Type { kNull, kBool, kNumber, kString, kArray, kObject } type = kNull;
  double number = 0.0;
  bool boolean = false;
  std::string string;
  std::vector<Json> array;
  std::map<std::string, Json> object;

  const Json& operator[](const std::string& key) const {
    static const Json null;
    const auto it = object.find(key);
    return it == object.end() ? null : it->second;
  }
};

class JsonParser {
 public:
  explicit JsonParser(const std::string& text) : s_(text) {}
  /// Parses the whole text; false (with the offset in `error`) if it is not valid JSON.
  bool parse(Json& out, std::string& error) {
    if (!value(out)) {
      error = "invalid JSON at offset " + std::to_string(i_);
      return false;
    }
    space();
    if (i_ != s_.size()) {
      error = "trailing characters at offset " + std::to_string(i_);
      return false;
    }
    return true;
  }

 private:
  void space() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool literal(const char* word) {
    const std::string w(word);
    if (s_.compare(i_, w.size(), w) != 0) return false;
    i_ += w.size();
    return true;
  }
  bool str(std::string& out) {
    if (i_ >= s_.size() || s_[i_] != '"') return false;
    ++i_;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\') {
        if (++i_ >= s_.size()) return false;
      }
      out += s_[i_++];
    }
    if (i_ >= s_.size()) return false;
    ++i_;
    return true;
  }
  bool value(Json& v) {
    space();
    if (i_ >= s_.size()) return false;
    const char c = s_[i_];
    if (c == '{') {
      v.type = Json::kObject;
      ++i_;
      space();
      if (i_ < s_.size() && s_[i_] == '}') return ++i_, true;
      for (;;) {
        space();
        std::string key;
        if (!str(key)) return false;
        space();
        if (i_ >= s_.size() || s_[i_] != ':') return false;
        ++i_;
        Json item;
        if (!value(item)) return false;
        if (v.object.count(key) != 0) return false;  // duplicate keys are an error here
        v.object.emplace(key, std::move(item));
        space();
        if (i_ < s_.size() && s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (i_ < s_.size() && s_[i_] == '}') return ++i_, true;
        return false;
      }
    }
    if (c == '[') {
      v.type = Json::kArray;
      ++i_;
      space();
      if (i_ < s_.size() && s_[i_] == ']') return ++i_, true;
      for (;;) {
        Json item;
        if (!value(item)) return false;
        v.array.push_back(std::move(item));
        space();
        if (i_ < s_.size() && s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (i_ < s_.size() && s_[i_] == ']') return ++i_, true;
        return false;
      }
    }
    if (c == '"') {
      v.type = Json::kString;
      return str(v.string);
    }
    if (literal("true")) return v.type = Json::kBool, v.boolean = true, true;
    if (literal("false")) return v.type = Json::kBool, true;
    if (literal("null")) return v.type = Json::kNull, true;
    // Number: JSON grammar -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?
    const std::size_t start = i_;
    if (s_[i_] == '-') ++i_;
    if (i_ >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[i_]))) return false;
    if (s_[i_] == '0') {
      ++i_;
    } else {
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    if (i_ < s_.size() && s_[i_] == '.') {
      ++i_;
      if (i_ >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[i_]))) return false;
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      ++i_;
      if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
      if (i_ >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[i_]))) return false;
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    v.type = Json::kNumber;
    v.number = std::stod(s_.substr(start, i_ - start));
    return true;
  }

  const std::string& s_;
  std::size_t i_ = 0;
};

TEST(TrackingEvalJson, ReaderRejectsMalformedText) {
  Json j;
  std::string error;
  EXPECT_TRUE(JsonParser("{\"a\": [1, -2.5e3, null, true], \"b\": \"x\"}").parse(j, error));
  EXPECT_DOUBLE_EQ(j["a"].array[1].number, -2500.0);
  EXPECT_FALSE(JsonParser("{\"a\": nan}").parse(j, error));
  EXPECT_FALSE(JsonParser("{\"a\": 1,}").parse(j, error));
  EXPECT_FALSE(JsonParser("{\"a\": 1} x").parse(j, error));
  EXPECT_FALSE(JsonParser("[01]").parse(j, error));
}

// ---- scenes, variation, static map ----------------------------------------------------------

TEST(TrackingEvalScenes, EveryEvalSceneLoadsAndKeepsPeopleInsideTheTrackedArea) {
  ASSERT_EQ(evalScenes().size(), 5u);
  for (const EvalScene& e : evalScenes()) {
    SCOPED_TRACE(e.name);
    const sim::Scene scene = sim::loadScene(resourcePath(e.file));
    ASSERT_EQ(scene.sensors.size(), 4u);  // two S300, two Kinects
    int lasers = 0;
    for (const sim::SensorSpec& s : scene.sensors) lasers += s.type == sim::SensorType::kLaser;
    EXPECT_EQ(lasers, 2);
    for (const sim::PersonSpec& p : scene.people) {
      EXPECT_TRUE(e.inArea(p.start)) << p.name;
      for (const sim::Waypoint& w : p.path) {
        EXPECT_TRUE(e.inArea(w.position)) << p.name;
        EXPECT_LE(w.speed, sim::kMaxPersonSpeed);
      }
    }
  }
  const sim::Scene crowded = sim::loadScene(resourcePath(evalScene("crowded").file));
  EXPECT_EQ(crowded.people.size() + crowded.trolleys.size(), 15u);
  EXPECT_THROW(evalScene("nope"), UnknownNameError);
}

TEST(TrackingEvalScenes, SeedVariationIsBoundedAndDeterministic) {
  const sim::Scene scene = sim::loadScene(resourcePath(evalScene("crowded").file));
  const sim::Scene same = variedScene(scene, 0);
  EXPECT_EQ(sim::toYaml(same), sim::toYaml(scene));
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const sim::Scene a = variedScene(scene, seed);
    EXPECT_EQ(sim::toYaml(a), sim::toYaml(variedScene(scene, seed)));
    EXPECT_NE(sim::toYaml(a), sim::toYaml(scene));
    double factor = 0.0;
    for (std::size_t i = 0; i < scene.people.size(); ++i) {
      const sim::PersonSpec& p0 = scene.people[i];
      const sim::PersonSpec& p1 = a.people[i];
      EXPECT_LE((p1.start - p0.start).cwiseAbs().maxCoeff(), 0.15);
      EXPECT_GE(p1.start_time - p0.start_time, 0.0);
      EXPECT_LE(p1.start_time - p0.start_time, 0.8);
      for (std::size_t k = 0; k < p0.path.size(); ++k) {
        const double f = p1.path[k].speed / p0.path[k].speed;
        if (factor == 0.0) factor = f;
        EXPECT_NEAR(f, factor, 1e-12);  // one factor for every speed: circuits keep spacing
        EXPECT_LE(p1.path[k].speed, sim::kMaxPersonSpeed);
      }
    }
    EXPECT_GE(factor, 0.92);
    EXPECT_LE(factor, 1.08);
    for (std::size_t s = 0; s < scene.sensors.size(); ++s) {
      EXPECT_NE(a.sensors[s].seed, scene.sensors[s].seed);
    }
  }
}

TEST(TrackingEvalScenes, StaticFootprintsOfRotatedBoxes) {
  sim::Scene scene;
  sim::ObjectSpec floor;
  floor.name = "floor";
  floor.kind = sim::ObjectKind::kFloor;
  floor.shape = Shape::box(5, 5, 0.05);
  sim::ObjectSpec bench;
  bench.name = "bench";
  bench.kind = sim::ObjectKind::kWorkbench;
  bench.shape = Shape::box(1.2, 0.6, 0.9);
  bench.world_T_object =
      Eigen::Translation3d(1.0, -2.0, 0.45) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ());
  sim::ObjectSpec tilted = bench;  // tilted about x: the floor outline's bounding rectangle
  tilted.name = "tilted";
  tilted.shape = Shape::box(1.0, 0.4, 0.2);
  tilted.world_T_object =
      Eigen::Translation3d(-1.0, 0.0, 0.5) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX());
  scene.objects = {floor, bench, tilted};
  const std::vector<StaticFootprint> f = staticFootprints(scene);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_NEAR(f[0].center.x(), 1.0, 1e-12);
  EXPECT_NEAR(f[0].center.y(), -2.0, 1e-12);
  EXPECT_NEAR(f[0].size.x(), 1.2, 1e-12);
  EXPECT_NEAR(f[0].size.y(), 0.6, 1e-12);
  EXPECT_NEAR(f[0].yaw, 0.5, 1e-12);
  // Rotated by 90 deg about x, the 0.4 m edge stands up and the 0.2 m edge lies along y.
  EXPECT_NEAR(f[1].center.x(), -1.0, 1e-9);
  EXPECT_NEAR(f[1].size.x(), 1.0, 1e-6);
  EXPECT_NEAR(f[1].size.y(), 0.2, 1e-6);
  EXPECT_EQ(f[1].yaw, 0.0);
}

TEST(TrackingEvalScenes, PolygonDistanceAndBaseMotion) {
  const std::vector<Eigen::Vector2d> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_EQ(polygonDistance(square, {0.5, 0.5}), 0.0);
  EXPECT_NEAR(polygonDistance(square, {2.0, 0.5}), 1.0, 1e-15);
  EXPECT_NEAR(polygonDistance(square, {2.0, 2.0}), std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(polygonDistance(square, {0.5, -0.25}), 0.25, 1e-15);
  const BaseMotion m{0.3, 3.0, 2.0};  // period 10 s
  EXPECT_EQ(m.velocityAt(1.0), 0.3);
  EXPECT_EQ(m.velocityAt(4.0), 0.0);
  EXPECT_EQ(m.velocityAt(6.0), -0.3);
  EXPECT_EQ(m.velocityAt(9.0), 0.0);
  EXPECT_EQ(m.velocityAt(11.0), 0.3);
  EXPECT_EQ(BaseMotion{}.velocityAt(1.0), 0.0);
}

// ---- the scoring protocol on a hand-made run -------------------------------------------------

EvalBody body(const char* name, double x, double y, bool visible, bool in_area = true) {
  EvalBody b;
  b.name = name;
  b.position = {x, y};
  b.radius = 0.3;
  b.visible = visible;
  b.in_area = in_area;
  return b;
}

EvalTrack track(std::uint64_t id, double x, double y, bool in_area = true) {
  EvalTrack t;
  t.id = id;
  t.position = {x, y};
  t.in_area = in_area;
  return t;
}

TEST(TrackingEvalScoring, StaticObjectsAndUnseenBodiesAreDistractors) {
  // Two frames. Body a is seen and tracked (track 1, 0.1 m off); body b is tracked (track 2,
  // 0.2 m off) but seen by no sensor; track 3 sits on the static box; track 4 is a plain false
  // positive in frame 1; body c is outside the tracked area with track 5 on it (both ignored);
  // in frame 1 body b is missed.
  RunRecord run;
  run.static_outlines = {{{2, 2}, {3, 2}, {3, 3}, {2, 3}}};
  EvalFrame f0;
  f0.time = 0.5;
  f0.bodies = {body("a", 0, 0, true), body("b", 1, 0, false), body("c", 5, 5, true, false)};
  f0.tracks[0] = {track(1, 0.1, 0), track(2, 1.2, 0), track(3, 2.5, 2.5), track(5, 5, 5, false)};
  EvalFrame f1 = f0;
  f1.time = 0.6;
  f1.tracks[0] = {track(1, 0, 0.1), track(3, 2.4, 1.9), track(4, -2, -2)};
  run.frames = {f0, f1};
  // all: truths a, b in both frames (4 points); matches a-1 (x2), b-2 (frame 0); FN b in frame
  // 1; FP track 4; track 3 removed (on the static object, 0 and 0.1 m from it).
  const MotMetrics all = scoreRuns({&run}, 0, false);
  EXPECT_EQ(all.truth_points, 4);
  EXPECT_EQ(all.matches, 3);
  EXPECT_EQ(all.false_negatives, 1);
  EXPECT_EQ(all.false_positives, 1);
  EXPECT_EQ(all.id_switches, 0);
  EXPECT_NEAR(all.mota, 1.0 - 2.0 / 4.0, 1e-12);
  EXPECT_NEAR(all.motp, (0.1 + 0.2 + 0.1) / 3.0, 1e-12);
  // visible: only a counts (2 points); track 2 on the unseen b is removed with it.
  const MotMetrics vis = scoreRuns({&run}, 0, true);
  EXPECT_EQ(vis.truth_points, 2);
  EXPECT_EQ(vis.matches, 2);
  EXPECT_EQ(vis.false_negatives, 0);
  EXPECT_EQ(vis.false_positives, 1);
  EXPECT_NEAR(vis.mota, 0.5, 1e-12);
  // Two copies of the run are scored as two sequences: their ids never match each other.
  const MotMetrics twice = scoreRuns({&run, &run}, 0, false);
  EXPECT_EQ(twice.truth_points, 8);
  EXPECT_EQ(twice.id_switches, 0);
  EXPECT_NEAR(twice.mota, all.mota, 1e-12);
  EXPECT_EQ(twice.truth_ids, 2 * all.truth_ids);
}

// ---- the smoke run ---------------------------------------------------------------------------

TEST(TrackingEvalScoring, PredictionBoundOnHandMadePairs) {
  // 20 pairs, true and body radius 0.3 m, centre errors 0.01 .. 0.20 m along rotating
  // directions, isotropic covariance (sigma 0.1 m), the tracker's ellipse k = 1.5 (0.15 m), the
  // constant-velocity oracle off by half the error. 95 % of 20 = 19 pairs.
  std::vector<PredictionPair> pairs;
  for (int i = 1; i <= 20; ++i) {
    PredictionPair p;
    const double a = 0.7 * i;
    p.error = 0.01 * i * Eigen::Vector2d(std::cos(a), std::sin(a));
    p.true_radius = 0.3;
    p.body_radius = 0.3;
    p.covariance = 0.01 * Eigen::Matrix2d::Identity();
    p.semi_axes = Eigen::Vector2d(0.15, 0.15);
    p.velocity = Eigen::Vector2d(1.0, 0.0);
    p.oracle_error = 0.5 * p.error;
    pairs.push_back(p);
  }
  const PredictionBound b = predictionBound(pairs);
  EXPECT_EQ(b.pairs, 20);
  EXPECT_NEAR(b.error_median, 0.11, 1e-12);  // the 11th smallest
  EXPECT_NEAR(b.error_p95, 0.19, 1e-12);     // the 19th smallest
  EXPECT_NEAR(b.oracle_error_p95, 0.095, 1e-12);
  EXPECT_NEAR(b.body_minus_true_median, 0.0, 1e-12);
  EXPECT_NEAR(b.body_below_true, 0.0, 1e-12);
  EXPECT_NEAR(b.tracker_coverage, 0.75, 1e-12);      // errors up to 0.15 m
  EXPECT_NEAR(b.true_radius_coverage, 0.75, 1e-12);  // r_true = r_body here
  EXPECT_NEAR(b.true_centre_coverage, 1.0, 1e-12);
  std::map<std::string, ShapeBound> shapes;
  for (const ShapeBound& sb : b.shapes) shapes[sb.shape] = sb;
  // Disc r_true + s: s = 0.19 m, area ((0.3 + 0.19) / 0.3)^2 = 2.6678.
  const double ratio = (0.49 / 0.3) * (0.49 / 0.3);
  ASSERT_EQ(shapes.count("disc r_true + s"), 1u);
  EXPECT_NEAR(shapes["disc r_true + s"].parameter, 0.19, 1e-6);
  EXPECT_NEAR(shapes["disc r_true + s"].coverage, 0.95, 1e-12);
  EXPECT_NEAR(shapes["disc r_true + s"].median_area_ratio, ratio, 1e-4);
  // k sigma = 0.19 m: k = 1.9, for the disc and (isotropic) the ellipse alike.
  EXPECT_NEAR(shapes["disc r_body + k sqrt(lambda_max)"].parameter, 1.9, 1e-5);
  EXPECT_NEAR(shapes["r_body + k-sigma ellipse"].parameter, 1.9, 1e-5);
  EXPECT_NEAR(shapes["r_body + k-sigma ellipse"].median_area_ratio, ratio, 1e-4);
  // The tracker's 0.15 m ellipse needs 0.04 m more body radius.
  EXPECT_NEAR(shapes["tracker's ellipse, r_body + m"].parameter, 0.04, 1e-6);
  // The oracle: s = 0.095 m.
  EXPECT_NEAR(shapes["CV oracle: disc r_true + s"].parameter, 0.095, 1e-6);
  EXPECT_NEAR(shapes["CV oracle: disc r_true + s"].median_area_ratio,
              (0.395 / 0.3) * (0.395 / 0.3), 1e-4);
  // The velocity ellipse is never worse than the disc of the same family (aspect 1 is tried).
  EXPECT_LE(shapes["r_body + velocity ellipse"].median_area_ratio,
            shapes["disc r_body + s"].median_area_ratio + 1e-6);
  EXPECT_GE(shapes["r_body + velocity ellipse"].coverage, 0.95);
}

TEST(TrackingEvalSmoke, ShortNominalRunScoresAndWritesParsableJson) {
  const EvalScene& scene = evalScene("nominal");
  RunOptions options;
  options.duration = 2.5;
  options.camera_decimation = 2;  // the default: 320 x 240
  options.record_picture = true;
  const RunRecord run = runScene(scene, 0, options);
  // Evaluation times 0.5, 0.6, ..., 2.5 s; S300 at 25 Hz and Kinects at 30 Hz for 2.5 s.
  ASSERT_EQ(run.frames.size(), 21u);
  EXPECT_NEAR(run.frames.back().time, 2.5, 1e-9);
  EXPECT_EQ(run.laser_frames, 2 * 63);  // stamps 0, 0.04, ..., 2.48 and 0.02, ..., 2.5
  EXPECT_NEAR(static_cast<double>(run.depth_frames), 150.0, 2.0);
  EXPECT_EQ(run.score[0].stats.frames_invalid, 0u);
  EXPECT_EQ(run.score[0].stats.frames_stale, 0u);
  // The lasers see all four people: every one is visible at every evaluation time (none is
  // hidden for more than 0.1 s in this scene's first seconds).
  for (const EvalFrame& f : run.frames) {
    ASSERT_EQ(f.bodies.size(), 4u);
    for (const EvalBody& b : f.bodies) EXPECT_TRUE(b.visible) << b.name << " at " << f.time;
  }
  const SceneFigures figures = sceneFigures({run});
  // A loose bound: the tracker finds most people most of the time.
  EXPECT_GT(figures.all[0].recall, 0.5);
  EXPECT_GT(figures.all[0].mota, -1.0);
  EXPECT_LT(figures.all[0].motp, 0.5);

  Json j;
  std::string error;
  const std::string text = toJson(figures);
  ASSERT_TRUE(JsonParser(text).parse(j, error)) << error << "\n" << text;
  EXPECT_EQ(j["scene"].string, "nominal");
  EXPECT_EQ(j["seeds"].number, 1.0);
  const Json& features = j["trackers"]["features"];
  ASSERT_EQ(features["all"].type, Json::kObject);
  EXPECT_NEAR(features["all"]["mota"].number, figures.all[0].mota, 1e-5);
  EXPECT_EQ(features["all"]["truth_points"].number,
            static_cast<double>(figures.all[0].truth_points));
  EXPECT_EQ(features["all"]["truth_points"].number, 84.0);  // 4 people x 21 times
  EXPECT_EQ(j["trackers"]["baseline"]["all"]["truth_points"].number, 84.0);
  ASSERT_EQ(features["prediction"].type, Json::kArray);
  EXPECT_EQ(features["prediction"].array.size(), 11u);  // 0 .. 1 s in 0.1 s steps
  EXPECT_NEAR(features["prediction"].array[5]["horizon"].number, 0.5, 1e-9);

  const std::string svg = renderTrackSvg(run);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("alice"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
}

}  // namespace
