// Moving AI benchmark runner: solves every scenario of every map in pure-grid mode
// (AStarOptions::pureGrid(): 8-connected, no corner cutting, octile cost) and checks each cost
// against the .scen file's optimal length (relative tolerance 1e-5 of max(1, optimal): the
// files print ~6 significant digits). A scenario of optimal length 0 with start != goal is an
// unreachable pair (the dao set has 173): it passes when the planner says kUnreachable
// (checkMovingAiResult()).
//
//   movingai_runner [--every N] [PATH ...]
//
// PATH is a folder (searched recursively for *.map files with a <map>.scen beside them) or a
// .map file; without one, $MBOT_DATASETS/movingai or else <workspace>/../shared/datasets/movingai
// (the folder the Moving AI gtest uses, found from this source file's location). --every N
// solves scenarios 0, N, 2N... of each file. Prints one row per map: scenarios in the file and
// solved, how many of those were expected unreachable, failures, the obstacle distance grid
// build and AStarPlanner::setGrid() times (ms, once per map), the mean, median and maximum
// planning time (us of this thread's CPU time, CLOCK_THREAD_CPUTIME_ID, around plan() only, so
// other processes on a loaded machine do not count), the median and mean nodes expanded, the
// planning time per expansion (ns: summed time / summed expansions, a number comparable with
// other planners' per-expansion costs), and the summed planning time (s).
//
// Exit code: 0 when every scenario was answered correctly (solved optimally, or found
// unreachable when its file says so), 1 when one was not or a map or scenario file could not
// be read, 2 on a usage error.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/planning/astar_planner.h"
#include "mbot_core/planning/movingai.h"
#include "mbot_core/planning/obstacle_distance_grid.h"

namespace {

namespace fs = std::filesystem;
using mbot::planning::AStarOptions;
using mbot::planning::AStarPlanner;
using mbot::planning::MovingAiScenario;
using mbot::planning::ObstacleDistanceGrid;
using mbot::planning::ObstacleDistanceOptions;
using mbot::planning::PlanResult;
using Clock = std::chrono::steady_clock;

constexpr double kRelativeTolerance = 1e-5;
constexpr int kFailuresShown = 5;

// $MBOT_DATASETS/movingai, else .../src/mbot_core/tools/this.cpp ->
// .../../shared/datasets/movingai.
fs::path defaultDatasetDir() {
  fs::path p = fs::path(__FILE__);
  for (int up = 0; up < 4; ++up) p = p.parent_path();
  return fs::path(mbot::planning::movingAiDatasetDir(p.string())).lexically_normal();
}

// This thread's CPU time (s).
double threadCpuS() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct MapJob {
  fs::path map_file;
  std::string label;  // path relative to the folder given, without ".map"
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  const double hi = v[mid];
  if (v.size() % 2 == 1) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + mid));
}

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void usage(const char* argv0) {
  std::fprintf(stderr,
               "usage: %s [--every N] [PATH ...]\n"
               "  PATH: a folder searched recursively for *.map with <map>.scen, or .map files\n"
               "        (default %s)\n"
               "  --every N: solve every N-th scenario of each file (default 1 = all)\n",
               argv0, defaultDatasetDir().string().c_str());
}

// Appends the maps under `path` (or `path` itself) to `jobs`; false with a message if none.
bool collect(const fs::path& path, std::vector<MapJob>* jobs) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    std::vector<MapJob> found;
    for (fs::recursive_directory_iterator it(path, ec), end; !ec && it != end; it.increment(ec)) {
      const fs::path& f = it->path();
      if (f.extension() != ".map" || !it->is_regular_file()) continue;
      if (!fs::exists(f.string() + ".scen")) continue;
      fs::path label = f.lexically_relative(path);
      label.replace_extension();
      found.push_back({f, label.string()});
    }
    if (ec) {
      std::fprintf(stderr, "%s: %s\n", path.string().c_str(), ec.message().c_str());
      return false;
    }
    if (found.empty()) {
      std::fprintf(stderr, "%s: no *.map with a .map.scen beside it\n", path.string().c_str());
      return false;
    }
    std::sort(found.begin(), found.end(),
              [](const MapJob& a, const MapJob& b) { return a.label < b.label; });
    jobs->insert(jobs->end(), found.begin(), found.end());
    return true;
  }
  if (!fs::is_regular_file(path, ec)) {
    std::fprintf(stderr, "%s: no such file or folder\n", path.string().c_str());
    return false;
  }
  jobs->push_back({path, path.stem().string()});
  return true;
}

struct MapRow {
  size_t in_file = 0;
  int solved = 0;       // scenarios run
  int unreachable = 0;  // of those, expected unreachable (isUnreachableScenario())
  int failures = 0;
  double dist_ms = 0.0;
  double set_grid_ms = 0.0;
  std::vector<double> plan_us;
  std::vector<double> expanded;
};

// Runs one map; false when its files could not be used (reported on stderr).
bool runMap(const MapJob& job, int every, MapRow* row) {
  mbot::common::OccupancyMap map;
  std::vector<MovingAiScenario> scen;
  std::string error;
  if (!mbot::planning::loadMovingAiMap(job.map_file.string(), &map, &error) ||
      !mbot::planning::loadMovingAiScenarios(job.map_file.string() + ".scen", &scen, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return false;
  }
  error = mbot::planning::checkScenariosFitMap(scen, map);
  if (!error.empty()) {
    std::fprintf(stderr, "%s.scen: %s\n", job.map_file.string().c_str(), error.c_str());
    return false;
  }
  row->in_file = scen.size();

  ObstacleDistanceOptions dopt;
  dopt.max_distance_m = 1.0;  // pure-grid mode only asks "obstacle or not"
  Clock::time_point t0 = Clock::now();
  const ObstacleDistanceGrid grid(map, dopt);
  row->dist_ms = msSince(t0);
  AStarPlanner planner(AStarOptions::pureGrid());
  t0 = Clock::now();
  planner.setGrid(grid);
  row->set_grid_ms = msSince(t0);

  for (size_t i = 0; i < scen.size(); i += static_cast<size_t>(every)) {
    const MovingAiScenario& s = scen[i];
    const double c0 = threadCpuS();
    const PlanResult r = planner.plan(s.start, s.goal);
    const double us = (threadCpuS() - c0) * 1e6;
    ++row->solved;
    if (mbot::planning::isUnreachableScenario(s)) ++row->unreachable;
    row->plan_us.push_back(us);
    row->expanded.push_back(r.nodes_expanded);
    const std::string problem = mbot::planning::checkMovingAiResult(s, r, kRelativeTolerance);
    if (problem.empty()) continue;
    if (++row->failures <= kFailuresShown) {
      std::fprintf(stderr, "%s: scenario %zu (%d, %d) -> (%d, %d): %s\n", job.label.c_str(), i,
                   s.start.col, s.start.row, s.goal.col, s.goal.row, problem.c_str());
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  int every = 1;
  std::vector<fs::path> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      usage(argv[0]);
      return 0;
    }
    if (arg == "--every") {
      char* end = nullptr;
      const long n = i + 1 < argc ? std::strtol(argv[i + 1], &end, 10) : 0;
      if (i + 1 >= argc || *end != '\0' || n < 1 || n > 1000000) {
        std::fprintf(stderr, "--every needs an integer >= 1\n");
        usage(argv[0]);
        return 2;
      }
      every = static_cast<int>(n);
      ++i;
      continue;
    }
    if (arg.size() > 1 && arg[0] == '-') {
      std::fprintf(stderr, "unknown option %s\n", arg.c_str());
      usage(argv[0]);
      return 2;
    }
    paths.push_back(arg);
  }
  if (paths.empty()) paths.push_back(defaultDatasetDir());
  for (const fs::path& p : paths) std::printf("input: %s\n", p.string().c_str());

  bool all_ok = true;
  std::vector<MapJob> jobs;
  for (const fs::path& p : paths) all_ok = collect(p, &jobs) && all_ok;

  const std::string which =
      every == 1 ? "all scenarios" : "one scenario in " + std::to_string(every) + " (--every)";
  std::printf(
      "Moving AI, pure-grid A* (8-connected, no corner cutting), cost == optimal within "
      "%g relative; %s\n",
      kRelativeTolerance, which.c_str());
  std::printf("%-22s %6s %6s %7s %5s %8s %8s %9s %9s %9s %9s %9s %7s %8s\n", "map", "scen",
              "solved", "unreach", "fail", "dist_ms", "setg_ms", "mean_us", "med_us", "max_us",
              "med_exp", "mean_exp", "ns_exp", "total_s");
  int total_solved = 0;
  int total_unreachable = 0;
  int total_failures = 0;
  double total_s = 0.0;
  double total_expanded = 0.0;
  for (const MapJob& job : jobs) {
    MapRow row;
    if (!runMap(job, every, &row)) {
      std::printf("%-22s %6s\n", job.label.c_str(), "ERROR");
      all_ok = false;
      continue;
    }
    double sum_us = 0.0;
    for (double us : row.plan_us) sum_us += us;
    double sum_exp = 0.0;
    for (double e : row.expanded) sum_exp += e;
    const double max_us =
        row.plan_us.empty() ? 0.0 : *std::max_element(row.plan_us.begin(), row.plan_us.end());
    const double count = std::max<double>(1.0, row.plan_us.size());
    std::printf("%-22s %6zu %6d %7d %5d %8.1f %8.1f %9.1f %9.1f %9.1f %9.0f %9.0f %7.1f %8.2f\n",
                job.label.c_str(), row.in_file, row.solved, row.unreachable, row.failures,
                row.dist_ms, row.set_grid_ms, sum_us / count, median(row.plan_us), max_us,
                median(row.expanded), sum_exp / count, sum_exp > 0 ? 1e3 * sum_us / sum_exp : 0.0,
                sum_us * 1e-6);
    std::fflush(stdout);
    total_solved += row.solved;
    total_unreachable += row.unreachable;
    total_failures += row.failures;
    total_s += sum_us * 1e-6;
    total_expanded += sum_exp;
    if (row.failures > 0) all_ok = false;
  }
  std::printf("%-22s %6s %6d %7d %5d %8s %8s %9s %9s %9s %9s %9s %7.1f %8.2f\n", "total", "",
              total_solved, total_unreachable, total_failures, "", "", "", "", "", "", "",
              total_expanded > 0 ? 1e9 * total_s / total_expanded : 0.0, total_s);
  std::printf("%s\n", all_ok
                          ? "OK: every scenario solved optimally (or found unreachable as expected)"
                          : "FAILED: see the messages above (stderr)");
  return all_ok ? 0 : 1;
}
