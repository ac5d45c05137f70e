// eval_tracking: the tracking evaluation of docs/tracking.md. For every evaluation scene
// (share/safemanip/scenes/tracking_*.yaml) and seed, the simulator renders the demonstrator's two
// SICK S300 and two Kinects; the same frames go to the tracker with the paper's feature term and
// to the position-only baseline; the program prints per scene both trackers side by side with the
// targets (CLEAR MOT, IDF1, HOTA for all and for visible bodies, velocity RMSE, moving / static
// F1, containment of the true future footprints in the predicted areas over the horizon).
//
// Usage: eval_tracking [--seeds N] [--scene NAME]... [--duration S] [--json FILE] [--svg DIR]
//                      [--camera-decimation D] [--threads T] [--debug-switches]
//                      [--set NAME=VALUE]...
//   --seeds N              seeds 0 .. N-1 per scene (default 20; seed 0 is the scene as written)
//   --scene NAME           only this scene (repeatable): nominal, crowded, crossings, handover,
//                          stop_and_go
//   --duration S           simulated seconds per run (default: the scene's, 12 s or 14 s)
//   --json FILE            writes every figure as JSON
//   --svg DIR              writes DIR/tracking_<scene>.svg, the top view of seed 0
//   --camera-decimation D  renders the Kinects at 1/D resolution per axis (default 2: the
//                          Kinect's 320 x 240 mode, with the tracker's depth stride halved, so
//                          the tracker integrates the same 19,200 points per frame; 1: 640 x 480)
//   --threads T            runs seeds on T threads (default 1)
//   --debug-switches       prints every identity switch of both trackers (seed, time, body,
//                          old and new track, cause, distances, speeds) and the count per cause
//   --set NAME=VALUE       sets an option of the tracker with features (the baseline stays
//                          TrackerOptions().baseline()), repeatable; NAME is one of
//                          motion_model (cv or imm), acceleration_noise, k_sigma,
//                          min_body_radius, body_radius_margin, moving_significance,
//                          moving_exit_significance,
//                          min_moving_speed, moving_mode_probability, imm.standing_sojourn,
//                          imm.walking_sojourn, imm.walking_acceleration_noise,
//                          imm.standing_velocity_sigma, imm.standing_position_noise,
//                          initial_standing_probability; use_features, pair_wide_components
//                          (0 or 1)
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "safemanip/core/error.hpp"
#include "tracking/tracking_eval.hpp"

namespace {

using namespace safemanip;
using namespace safemanip::eval;

[[noreturn]] void usage(const char* message) {
  std::fprintf(stderr,
               "eval_tracking: %s\nusage: eval_tracking [--seeds N] [--scene NAME]... "
               "[--duration S] [--json FILE] [--svg DIR] [--camera-decimation D] [--threads T] "
               "[--debug-switches] [--set NAME=VALUE]...\n",
               message);
  std::exit(2);
}

/// Sets one named tracker option (see --set) or exits with a usage message.
void setOption(TrackerOptions& o, const std::string& assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos) usage(("--set needs NAME=VALUE, got '" + assignment + "'").c_str());
  const std::string name = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  if (name == "use_features" || name == "pair_wide_components") {
    if (text != "0" && text != "1") usage(("--set " + name + " needs 0 or 1").c_str());
    (name == "use_features" ? o.use_features : o.pair_wide_components) = text == "1";
    return;
  }
  if (name == "motion_model") {
    if (text == "cv") {
      o.motion_model = MotionModel::kConstantVelocity;
    } else if (text == "imm") {
      o.motion_model = MotionModel::kImm;
    } else {
      usage(("--set motion_model needs cv or imm, got '" + text + "'").c_str());
    }
    return;
  }
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v)) {
    usage(("--set " + name + " needs a number, got '" + text + "'").c_str());
  }
  const std::map<std::string, double*> fields = {
      {"acceleration_noise", &o.acceleration_noise},
      {"k_sigma", &o.k_sigma},
      {"min_body_radius", &o.min_body_radius},
      {"body_radius_margin", &o.body_radius_margin},
      {"moving_significance", &o.moving_significance},
      {"moving_exit_significance", &o.moving_exit_significance},
      {"min_moving_speed", &o.min_moving_speed},
      {"moving_mode_probability", &o.moving_mode_probability},
      {"initial_standing_probability", &o.initial_standing_probability},
      {"imm.standing_sojourn", &o.imm.standing_sojourn},
      {"imm.walking_sojourn", &o.imm.walking_sojourn},
      {"imm.walking_acceleration_noise", &o.imm.walking_acceleration_noise},
      {"imm.standing_velocity_sigma", &o.imm.standing_velocity_sigma},
      {"imm.standing_position_noise", &o.imm.standing_position_noise}};
  const auto it = fields.find(name);
  if (it == fields.end()) usage(("--set: unknown option '" + name + "'").c_str());
  *it->second = v;
}

long parseInteger(const std::string& flag, const char* text, long min) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || v < min) {
    usage((flag + " needs an integer >= " + std::to_string(min) + ", got '" + text + "'").c_str());
  }
  return v;
}

// Every identity switch of both trackers with its cause, then the count per cause.
void printSwitches(const std::string& scene, const std::vector<RunRecord>& runs,
                   const MotOptions& mot) {
  static const char* const kCauses[] = {"exchange", "taken", "drift", "occlusion", "deleted"};
  for (int w = 0; w < 2; ++w) {
    const char* tracker = w == 0 ? "features" : "baseline";
    std::map<std::string, int> per_cause;
    int total = 0;
    std::printf("ID switches, %s, %s (seed time body: old -> new track, cause, distances [m], "
                "speeds [m/s])\n",
                scene.c_str(), tracker);
    for (const RunRecord& run : runs) {
      for (const SwitchEvent& e : switchEvents(run, w, mot)) {
        ++total;
        ++per_cause[e.cause];
        std::printf(
            "  seed %2llu t %5.1f s %-10s %3llu -> %3llu  %-9s%s%-10s last matched %5.1f s, "
            "to old %s, to new %.2f, nearest body %.2f, speed true %.2f track %.2f\n",
            static_cast<unsigned long long>(e.seed), e.time, e.body.c_str(),
            static_cast<unsigned long long>(e.old_track),
            static_cast<unsigned long long>(e.new_track), e.cause.c_str(),
            e.other_body.empty() ? "" : " with ", e.other_body.c_str(), e.last_time,
            std::isfinite(e.old_distance) ? (std::to_string(e.old_distance).substr(0, 4)).c_str()
                                          : "gone",
            e.new_distance, e.nearest_body, e.body_speed, e.track_speed);
      }
    }
    std::printf("  %s: %d switches:", tracker, total);
    for (const char* c : kCauses) std::printf(" %s %d", c, per_cause[c]);
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 20;
  int threads = 1;
  std::vector<std::string> scene_names;
  std::string json_path, svg_dir;
  bool debug_switches = false;
  RunOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> const char* {
      if (i + 1 >= argc) usage((a + " needs a value").c_str());
      return argv[++i];
    };
    if (a == "--seeds") {
      seeds = static_cast<int>(parseInteger(a, value(), 1));
    } else if (a == "--scene") {
      scene_names.emplace_back(value());
    } else if (a == "--duration") {
      const char* v = value();
      char* end = nullptr;
      options.duration = std::strtod(v, &end);
      if (end == v || *end != '\0' || !(options.duration > 0.0)) {
        usage((std::string("--duration needs seconds > 0, got '") + v + "'").c_str());
      }
    } else if (a == "--json") {
      json_path = value();
    } else if (a == "--svg") {
      svg_dir = value();
    } else if (a == "--camera-decimation") {
      options.camera_decimation = static_cast<int>(parseInteger(a, value(), 1));
    } else if (a == "--threads") {
      threads = static_cast<int>(parseInteger(a, value(), 1));
    } else if (a == "--debug-switches") {
      debug_switches = true;
    } else if (a == "--set") {
      setOption(options.tracker, value());
    } else if (a == "--help" || a == "-h") {
      usage("the tracking evaluation (docs/tracking.md)");
    } else {
      usage(("unknown argument '" + a + "'").c_str());
    }
  }

  std::string arguments;
  for (int i = 1; i < argc; ++i) arguments += (i > 1 ? " " : "") + std::string(argv[i]);
  std::printf("eval_tracking %s\n", arguments.c_str());
  try {
    std::vector<EvalScene> scenes;
    if (scene_names.empty()) {
      scenes = evalScenes();
    } else {
      for (const std::string& n : scene_names) scenes.push_back(evalScene(n));
    }
    const auto start = std::chrono::steady_clock::now();
    std::vector<SceneFigures> figures;
    for (const EvalScene& scene : scenes) {
      std::vector<RunRecord> runs(static_cast<std::size_t>(seeds));
      std::atomic<int> next{0};
      std::mutex error_mutex;
      std::string error;
      const auto worker = [&]() {
        for (int s = next++; s < seeds; s = next++) {
          try {
            RunOptions o = options;
            o.record_picture = !svg_dir.empty() && s == 0;
            runs[static_cast<std::size_t>(s)] = runScene(scene, static_cast<std::uint64_t>(s), o);
          } catch (const std::exception& e) {
            std::lock_guard<std::mutex> lock(error_mutex);
            error = e.what();
          }
        }
      };
      std::vector<std::thread> pool;
      for (int t = 1; t < std::min(threads, seeds); ++t) pool.emplace_back(worker);
      worker();
      for (std::thread& t : pool) t.join();
      if (!error.empty()) throw std::runtime_error(error);
      if (!svg_dir.empty()) {
        const std::string path = svg_dir + "/tracking_" + scene.name + ".svg";
        writeTrackSvg(path, runs.front());
        std::printf("wrote %s\n", path.c_str());
      }
      if (debug_switches) printSwitches(scene.name, runs, options.mot);
      figures.push_back(sceneFigures(runs, options.mot));
      std::printf("%s\n", table(figures.back()).c_str());
      std::fflush(stdout);
    }
    const double total =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("total wall time %.1f s (%d thread(s), camera decimation %d)\n", total, threads,
                options.camera_decimation);
    if (!json_path.empty()) {
      std::ofstream out(json_path);
      SAFEMANIP_CHECK(out.good(), FileError, json_path, ": cannot open for writing");
      out << "{\"program\": \"eval_tracking\", \"arguments\": \"" << arguments
          << "\", \"seeds\": " << seeds
          << ", \"camera_decimation\": " << options.camera_decimation
          << ", \"wall_seconds\": " << total << ", \"scenes\": [";
      for (std::size_t i = 0; i < figures.size(); ++i) {
        out << (i ? ",\n" : "\n") << toJson(figures[i]);
      }
      out << "\n]}\n";
      SAFEMANIP_CHECK(out.good(), FileError, json_path, ": write failed");
      std::printf("wrote %s\n", json_path.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "eval_tracking: %s\n", e.what());
    return 1;
  }
  return 0;
}
