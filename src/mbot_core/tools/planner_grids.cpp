// BotLab-style planner test (seed report III-C, Tables VIII-IX): plans every start/goal query
// of the generated grids of planning/test_grids.h (empty, filled, narrow, wide, convex, maze;
// 10 m x 10 m at 0.05 m) with the default AStarOptions (robot clearance and obstacle cost),
// an ObstacleDistanceGrid with default options and simplifyPath() at the planner's clearance.
//
//   planner_grids [--repeat N] [--grid NAME]
//
// Each query is planned N times (default 10). A planning time is this thread's CPU time
// (CLOCK_THREAD_CPUTIME_ID, so other processes on a loaded machine do not count) around
// AStarPlanner::plan() plus, for a found path, simplifyPath() (what a robot's plan request
// costs once the map is in place); the distance grid build and setGrid() are timed once per
// grid (steady clock) and printed separately. For successful and failed plans separately, per
// grid: count, min, mean, max, median (mean of the middle two for an even count) and standard
// deviation (population) in microseconds, and the time per node expanded (ns: summed time /
// summed expansions over the plans that expanded any), with and without simplifyPath().
//
// Checks, on the first repetition of each query: the status equals the query's expected one,
// and every path found passes checkPlannedPath() (each cell and each simplified segment keeps
// min_clearance_m, checked against the occupancy map). Exit code 0 when all checks pass, 1
// otherwise, 2 on a usage error.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "mbot_core/planning/astar_planner.h"
#include "mbot_core/planning/obstacle_distance_grid.h"
#include "mbot_core/planning/path_simplifier.h"
#include "mbot_core/planning/test_grids.h"

namespace {

using mbot::planning::AStarOptions;
using mbot::planning::AStarPlanner;
using mbot::planning::Cell;
using mbot::planning::ObstacleDistanceGrid;
using mbot::planning::ObstacleDistanceOptions;
using mbot::planning::PathSimplifierOptions;
using mbot::planning::PlanResult;
using mbot::planning::TestGrid;
using mbot::planning::TestGridQuery;
using mbot::planning::WorldPoint;
using Clock = std::chrono::steady_clock;

struct Stats {
  size_t count = 0;
  double min = 0.0;
  double mean = 0.0;
  double max = 0.0;
  double median = 0.0;
  double stddev = 0.0;
};

Stats stats(std::vector<double> v) {
  Stats s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / v.size();
  const size_t mid = v.size() / 2;
  s.median = v.size() % 2 == 1 ? v[mid] : 0.5 * (v[mid - 1] + v[mid]);
  double sq = 0.0;
  for (double x : v) sq += (x - s.mean) * (x - s.mean);
  s.stddev = std::sqrt(sq / v.size());
  return s;
}

// This thread's CPU time (us).
double threadCpuUs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

// times[g][k] us (plan_times[g][k] of it in plan() alone) for plans that expanded
// expanded[g][k] nodes. ns_exp: time per expansion, plan_ns_exp: plan() alone per expansion.
void printTable(const char* title, const std::vector<std::string>& names,
                const std::vector<std::vector<double>>& times,
                const std::vector<std::vector<double>>& plan_times,
                const std::vector<std::vector<double>>& expanded) {
  std::printf("\n%s (us)\n", title);
  std::printf("%-8s %6s %9s %9s %9s %9s %9s %7s %11s\n", "grid", "count", "min", "mean", "max",
              "median", "stddev", "ns_exp", "plan_ns_exp");
  for (size_t g = 0; g < names.size(); ++g) {
    const Stats s = stats(times[g]);
    if (s.count == 0) {
      std::printf("%-8s %6d %9s %9s %9s %9s %9s %7s %11s\n", names[g].c_str(), 0, "-", "-", "-",
                  "-", "-", "-", "-");
      continue;
    }
    double us = 0.0;
    double plan_us = 0.0;
    double exp = 0.0;
    for (size_t k = 0; k < times[g].size(); ++k) {
      if (expanded[g][k] > 0) {
        us += times[g][k];
        plan_us += plan_times[g][k];
        exp += expanded[g][k];
      }
    }
    std::printf("%-8s %6zu %9.1f %9.1f %9.1f %9.1f %9.1f %7.1f %11.1f\n", names[g].c_str(), s.count,
                s.min, s.mean, s.max, s.median, s.stddev, exp > 0 ? 1e3 * us / exp : 0.0,
                exp > 0 ? 1e3 * plan_us / exp : 0.0);
  }
}

void usage(const char* argv0) {
  std::fprintf(stderr,
               "usage: %s [--repeat N] [--grid NAME]\n"
               "  --repeat N: plan each query N times for the timing (default 10)\n"
               "  --grid NAME: only this grid (empty, filled, narrow, wide, convex, maze)\n",
               argv0);
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 10;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      usage(argv[0]);
      return 0;
    }
    if ((arg == "--repeat" || arg == "--grid") && i + 1 >= argc) {
      std::fprintf(stderr, "%s needs a value\n", arg.c_str());
      usage(argv[0]);
      return 2;
    }
    if (arg == "--repeat") {
      char* end = nullptr;
      const long n = std::strtol(argv[++i], &end, 10);
      if (*end != '\0' || n < 1 || n > 100000) {
        std::fprintf(stderr, "--repeat needs an integer in 1..100000\n");
        return 2;
      }
      repeat = static_cast<int>(n);
    } else if (arg == "--grid") {
      only = argv[++i];
    } else {
      std::fprintf(stderr, "unknown argument %s\n", arg.c_str());
      usage(argv[0]);
      return 2;
    }
  }

  std::vector<TestGrid> grids = mbot::planning::makeTestGrids();
  if (!only.empty()) {
    grids.erase(std::remove_if(grids.begin(), grids.end(),
                               [&only](const TestGrid& g) { return g.name != only; }),
                grids.end());
    if (grids.empty()) {
      std::fprintf(stderr, "no grid named %s\n", only.c_str());
      usage(argv[0]);
      return 2;
    }
  }

  const AStarOptions astar;  // defaults: the robot's clearance and obstacle cost
  const ObstacleDistanceOptions dist_options;
  PathSimplifierOptions simplify;
  simplify.min_clearance_m = astar.min_clearance_m;
  std::printf(
      "Planner test grids: A* min_clearance_m %.2f, cost_band_m %.2f, cost_weight %.1f, "
      "simplifyPath; %d repetition(s) per query\n",
      astar.min_clearance_m, astar.cost_band_m, astar.cost_weight, repeat);
  std::printf("%-8s %-46s %-17s %-17s %7s %7s %5s  %s\n", "grid", "query", "expected", "got",
              "nodes", "len_m", "wpts", "check");

  std::vector<std::string> names;
  std::vector<std::vector<double>> ok_us;
  std::vector<std::vector<double>> fail_us;
  std::vector<std::vector<double>> ok_exp;
  std::vector<std::vector<double>> ok_plan_us;  // plan() alone
  std::vector<std::vector<double>> fail_plan_us;
  std::vector<std::vector<double>> fail_exp;
  std::vector<double> build_ms;
  int checks = 0;
  int check_failures = 0;
  for (const TestGrid& g : grids) {
    names.push_back(g.name);
    ok_us.emplace_back();
    fail_us.emplace_back();
    ok_exp.emplace_back();
    ok_plan_us.emplace_back();
    fail_plan_us.emplace_back();
    fail_exp.emplace_back();
    Clock::time_point t0 = Clock::now();
    const ObstacleDistanceGrid grid(g.map, dist_options);
    AStarPlanner planner(astar);
    planner.setGrid(grid);
    build_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());

    for (const TestGridQuery& q : g.queries) {
      for (int k = 0; k < repeat; ++k) {
        const double c0 = threadCpuUs();
        const PlanResult r = planner.plan(q.start, q.goal);
        const double plan_us = threadCpuUs() - c0;
        std::vector<WorldPoint> waypoints;
        if (r.ok()) waypoints = mbot::planning::simplifyPath(r.cells, grid, simplify);
        const double us = threadCpuUs() - c0;
        (r.ok() ? ok_us : fail_us).back().push_back(us);
        (r.ok() ? ok_exp : fail_exp).back().push_back(r.nodes_expanded);
        (r.ok() ? ok_plan_us : fail_plan_us).back().push_back(plan_us);
        if (k > 0) continue;

        std::string problem;
        if (r.status != q.expected) {
          problem = std::string("expected ") + mbot::planning::toString(q.expected) + ", got " +
                    mbot::planning::toString(r.status) + (r.message.empty() ? "" : ": ") +
                    r.message;
        } else if (r.ok()) {
          Cell start;
          Cell goal;
          planner.worldToCell(q.start, &start);
          planner.worldToCell(q.goal, &goal);
          problem = mbot::planning::checkPlannedPath(g.map, dist_options, astar.min_clearance_m,
                                                     start, goal, r.cells, waypoints);
        }
        ++checks;
        if (!problem.empty()) ++check_failures;
        std::printf("%-8s %-46s %-17s %-17s %7d %7.2f %5zu  %s\n", g.name.c_str(), q.what.c_str(),
                    mbot::planning::toString(q.expected), mbot::planning::toString(r.status),
                    r.nodes_expanded, r.length_m, waypoints.size(),
                    problem.empty() ? "ok" : ("FAIL: " + problem).c_str());
      }
    }
  }

  printTable("Successful plans: A* plan() + simplifyPath() time", names, ok_us, ok_plan_us, ok_exp);
  printTable("Failed plans: A* plan() time", names, fail_us, fail_plan_us, fail_exp);
  std::printf("\nDistance grid build + setGrid() (ms):");
  for (size_t g = 0; g < names.size(); ++g) {
    std::printf(" %s %.2f", names[g].c_str(), build_ms[g]);
  }
  std::printf("\n\n%s: %d of %d query checks passed\n", check_failures == 0 ? "OK" : "FAILED",
              checks - check_failures, checks);
  return check_failures == 0 ? 0 : 1;
}
