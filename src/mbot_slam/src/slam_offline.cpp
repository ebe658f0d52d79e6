// slam_offline: runs the mbot_slam pipeline over rosbags as fast as the CPU allows (no roscore).
//
//   slam_offline BAG [BAG...] --out DIR [--config YAML]... [--set key=value]... [--mode M]
//                [--map-file YAML] [--scan-topic T] [--ground-truth-topic T] [--no-anchor]
//                [--reference FILE [--relations FILE] [--reference-max-dt S]
//                 [--reference-check]] [--quiet]
//                [--backend none|graph] [--graph-set key=value]...
//
// Reads /tf, /tf_static, the scan topic and the ground truth (nav_msgs/Odometry) in bag time
// order with the rosbag C++ API, feeds the same SlamPipeline as the node, and writes into DIR:
//   trajectory.tum   SLAM body pose per processed scan (TUM: t x y z qx qy qz qw)
//   odometry.tum     odometry at the same times, placed by its first pose on the ground truth
//                    (or on the SLAM start when there is none)
//   ground_truth.tum ground truth interpolated at the same times (when the bag has it)
//   map.yaml/.pgm    the final map (map_server format)
//   metrics.json     errors against the ground truth, update times, real-time factor, params,
//                    and the scores against the reference (below)
//   reference.tum, trajectory_aligned.tum, odometry_aligned.tum   with --reference: the
//                    reference poses placed in time, and the SLAM and odometry poses laid on
//                    them by their ATE alignment (for eval_slam.py's plots)
//
// Scoring (mbot_core/eval): with --reference FILE, or else against the bag's ground truth when it
// has one, the SLAM trajectory and the odometry (odometry.tum) are scored by
//   ATE       RMSE / mean / max position error after the SE(2) alignment (rotation and
//             translation, no scale) that fits the estimate best on the reference;
//   relative  the Kuemmerle et al. 2009 relative pose error: mean (and std) of the translational
//             and rotational error of the estimate's motion between the poses of each relation,
//             over consecutive reference poses by default or over the relations of
//             --relations FILE (Freiburg benchmark `.relations`: `[TAG] t1 t2 x y z roll pitch
//             yaw`, the reference motion in the frame of the pose at t1);
// and a table is printed. FILE is a TUM trajectory (`t x y z qx qy qz qw`), or a CARMEN log
// (plain or .gz; recognised by its FLASER lines) whose FLASER poses are the reference, e.g. a
// GMapping-corrected log: its scans are placed in time by matching their ranges (centimetres,
// every no-return equal) with the bag's scans, in order, because corrected logs often print
// degenerate timestamps. Estimate and reference poses pair up by nearest time within
// --reference-max-dt (0.02 s); relation times find their estimate poses the same way.
//
// --reference-check (with --reference) asks how good the reference itself is: for each relation
// (t1, t2) it fits the scan at t2 to the scan at t1 directly (the point-to-line refinement of
// mbot_core slam/scan_matcher.h, started from the SLAM's motion and from the reference's, the
// better fit kept; no windowed search, which slides along corridors), keeps the well-fitting ones
// (refined inliers >= 85 %, RMS <= 3 cm) and compares the three measurements of each such motion
// (reference, SLAM, scan-to-scan) by the three-cornered hat (mbot_core eval): each one's own
// translational error (rms, m) and the mean differences, in metrics.json "reference_check" and
// in the printed table. A reference made by another SLAM (a GMapping-corrected log) has errors
// of its own; they set a floor under the relative error no estimate can go below.
//
// --backend graph adds the pose-graph back end with loop closure (mbot_core
// slam/pose_graph_backend.h) behind the particle-filter front end: every processed scan's
// front-end pose and prepared rays go into the graph; trajectory.tum and map.yaml are then the
// optimised trajectory and the map rebuilt from the optimised keyframes (on the configured
// grid), and the front end's own are kept as trajectory_frontend.tum / map_frontend.yaml;
// graph.json lists the keyframes and closures. The scores (--reference or the ground truth) are
// those of the optimised trajectory. The back end's options are the config's graph/ keys, as
// the node reads them; --graph-set key=value then sets one by its field name in
// PoseGraphBackendOptions (e.g. loop_min_score=0.65). Default: the config's `backend` (none).
//
// The end of a bag: a scan whose newest ray is later than the bag's last odometry transform
// would wait for odometry that never comes and be dropped. At the end of the bag the last
// odom -> base transform is therefore extrapolated at the velocity of the last two (held when
// they are more than 1 s apart) for at most scan_wait_s, and the scans in that window are
// processed on it (counted as "extrapolated" in the summary and metrics.json).
// With ground truth and no --no-anchor, the SLAM map frame is anchored at the ground truth's
// first pose (initial_x_m / initial_y_m / initial_yaw_rad), so maps and poses compare with the
// world directly. Exit status 0 on success, 1 on bad arguments or unreadable input, with the
// reason on stderr.
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2/buffer_core.h>
#include <tf2_msgs/TFMessage.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "mbot_core/common/laser_rays.h"
#include "mbot_core/common/map_io.h"
#include "mbot_core/eval/trajectory_io.h"
#include "mbot_core/eval/trajectory_metrics.h"
#include "mbot_core/geometry/angles.h"
#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/slam/pose_graph_backend.h"
#include "mbot_core/slam/scan_matcher.h"
#include "mbot_slam/slam_params.h"
#include "mbot_slam/slam_pipeline.h"

namespace {

using mbot::geometry::Pose2D;

struct Args {
  std::vector<std::string> bags;
  std::string out_dir;
  std::vector<std::string> configs;  // --config, in order: a later file overrides
  std::map<std::string, std::string> sets;
  std::string scan_topic = "/scan";
  std::vector<std::string> truth_topics = {"/mbot_sim/ground_truth", "/ground_truth"};
  bool anchor = true;
  bool quiet = false;
  std::string reference;
  std::string relations;
  double reference_max_dt_s = 0.02;
  bool reference_check = false;
  std::string backend;  // empty: the config's `backend` (default none)
  std::map<std::string, std::string> graph_sets;
};

const char* kUsage =
    "usage: slam_offline BAG [BAG...] --out DIR [--config YAML]... [--set key=value]...\n"
    "                    [--mode slam|localization|mapping] [--map-file YAML]\n"
    "                    [--scan-topic T] [--ground-truth-topic T] [--no-anchor] [--quiet]\n"
    "                    [--reference TUM|CARMEN_LOG [--relations FILE] [--reference-max-dt S]\n"
    "                     [--reference-check]]\n"
    "                    [--backend none|graph] [--graph-set key=value]...\n";

bool parseArgs(int argc, char** argv, Args* a, std::string* error) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](std::string* v) {
      if (i + 1 >= argc) {
        *error = arg + " needs a value";
        return false;
      }
      *v = argv[++i];
      return true;
    };
    std::string v;
    if (arg == "--out") {
      if (!value(&a->out_dir)) return false;
    } else if (arg == "--config") {
      std::string path;
      if (!value(&path)) return false;
      a->configs.push_back(path);
    } else if (arg == "--set") {
      if (!value(&v)) return false;
      const size_t eq = v.find('=');
      if (eq == std::string::npos || eq == 0) {
        *error = "--set wants key=value, got '" + v + "'";
        return false;
      }
      a->sets[v.substr(0, eq)] = v.substr(eq + 1);
    } else if (arg == "--mode") {
      if (!value(&v)) return false;
      a->sets["mode"] = v;
    } else if (arg == "--map-file") {
      if (!value(&v)) return false;
      a->sets["map_file"] = v;
    } else if (arg == "--scan-topic") {
      if (!value(&a->scan_topic)) return false;
    } else if (arg == "--ground-truth-topic") {
      if (!value(&v)) return false;
      a->truth_topics = {v};
    } else if (arg == "--reference") {
      if (!value(&a->reference)) return false;
    } else if (arg == "--relations") {
      if (!value(&a->relations)) return false;
    } else if (arg == "--reference-max-dt") {
      if (!value(&v)) return false;
      char* end = nullptr;
      a->reference_max_dt_s = std::strtod(v.c_str(), &end);
      if (end != v.c_str() + v.size() || !(a->reference_max_dt_s > 0.0) ||
          !std::isfinite(a->reference_max_dt_s)) {
        *error = "--reference-max-dt wants a positive number of seconds, got '" + v + "'";
        return false;
      }
    } else if (arg == "--reference-check") {
      a->reference_check = true;
    } else if (arg == "--no-anchor") {
      a->anchor = false;
    } else if (arg == "--quiet") {
      a->quiet = true;
    } else if (arg == "--backend") {
      if (!value(&a->backend)) return false;
      if (a->backend != "none" && a->backend != "graph") {
        *error = "--backend wants none or graph, got '" + a->backend + "'";
        return false;
      }
    } else if (arg == "--graph-set") {
      if (!value(&v)) return false;
      const size_t eq = v.find('=');
      if (eq == std::string::npos || eq == 0) {
        *error = "--graph-set wants key=value, got '" + v + "'";
        return false;
      }
      a->graph_sets[v.substr(0, eq)] = v.substr(eq + 1);
    } else if (arg == "-h" || arg == "--help") {
      *error = "";
      return false;
    } else if (!arg.empty() && arg[0] == '-') {
      *error = "unknown option " + arg;
      return false;
    } else {
      a->bags.push_back(arg);
    }
  }
  if (a->bags.empty()) *error = "no bag given";
  if (a->out_dir.empty()) *error = "--out DIR is required";
  return error->empty();
}

double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

// Ground-truth samples, interpolated like the odometry history.
class Track {
 public:
  void add(double t, const Pose2D& p) {
    if (!t_.empty() && t <= t_.back()) return;
    t_.push_back(t);
    p_.push_back(p);
  }
  bool empty() const { return t_.empty(); }
  bool at(double t, Pose2D* out) const {
    if (t_.empty() || t < t_.front() || t > t_.back()) return false;
    const size_t i = std::lower_bound(t_.begin(), t_.end(), t) - t_.begin();
    if (t_[i] == t) {
      *out = p_[i];
      return true;
    }
    const double f = (t - t_[i - 1]) / (t_[i] - t_[i - 1]);
    const Pose2D& a = p_[i - 1];
    const Pose2D& b = p_[i];
    *out = {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y),
            mbot::geometry::wrapAngle(a.theta + f * mbot::geometry::wrapAngle(b.theta - a.theta))};
    return true;
  }
  const Pose2D& front() const { return p_.front(); }

 private:
  std::vector<double> t_;
  std::vector<Pose2D> p_;
};

void writeTum(std::ofstream& out, double t, const Pose2D& p) {
  char line[160];
  std::snprintf(line, sizeof(line), "%.6f %.6f %.6f 0 0 0 %.9f %.9f\n", t, p.x, p.y,
                std::sin(p.theta / 2.0), std::cos(p.theta / 2.0));
  out << line;
}

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out + "\"";
}

// The whole file as text; gzip-compressed files (magic 1f 8b) through `gzip -dc`.
bool readText(const std::string& path, std::string* text, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = "cannot read " + path;
    return false;
  }
  std::ostringstream all;
  all << in.rdbuf();
  *text = all.str();
  if (text->size() < 2 || static_cast<unsigned char>((*text)[0]) != 0x1f ||
      static_cast<unsigned char>((*text)[1]) != 0x8b) {
    return true;
  }
  if (path.find('\'') != std::string::npos) {
    *error = path + ": a gzip file name with a quote in it is not supported";
    return false;
  }
  FILE* pipe = popen(("gzip -dc -- '" + path + "'").c_str(), "r");
  if (!pipe) {
    *error = "cannot run gzip -dc on " + path;
    return false;
  }
  text->clear();
  char buf[65536];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof(buf), pipe)) > 0) text->append(buf, n);
  if (pclose(pipe) != 0) {
    *error = path + ": gzip -dc failed (a corrupt .gz file?)";
    return false;
  }
  return true;
}

// One scan of the bag, for placing a CARMEN reference in time.
struct BagScan {
  double stamp_s;
  std::vector<int32_t> key;
};

// The reference trajectory from --reference (see the header).
struct Reference {
  std::string kind;  // "TUM" / "CARMEN log"
  mbot::eval::Trajectory trajectory;
  int carmen_scans = 0;  // FLASER lines in the log
  int unmatched = 0;     // of them, not found in the bag
};

bool loadReference(const std::string& path, const std::vector<BagScan>& bag_scans,
                   double no_return_m, Reference* ref, std::string* error) {
  std::string text;
  if (!readText(path, &text, error)) return false;
  std::istringstream in(text);
  const bool carmen =
      text.compare(0, 7, "FLASER ") == 0 || text.find("\nFLASER ") != std::string::npos;
  if (!carmen) {
    ref->kind = "TUM";
    return mbot::eval::readTum(in, path, &ref->trajectory, error);
  }
  ref->kind = "CARMEN log";
  std::vector<mbot::eval::CarmenScan> scans;
  if (!mbot::eval::readCarmenScans(in, path, &scans, error)) return false;
  std::vector<std::vector<int32_t>> available, wanted;
  for (const BagScan& b : bag_scans) available.push_back(b.key);
  for (const auto& c : scans) wanted.push_back(mbot::eval::scanKey(c.ranges, no_return_m));
  const std::vector<long> match = mbot::eval::matchScans(available, wanted);
  ref->carmen_scans = static_cast<int>(scans.size());
  for (size_t i = 0; i < scans.size(); ++i) {
    if (match[i] < 0) {
      ++ref->unmatched;
      continue;
    }
    const double t = bag_scans[match[i]].stamp_s;
    if (!ref->trajectory.empty() && t <= ref->trajectory.back().t) continue;
    ref->trajectory.push_back({t, scans[i].pose});
  }
  if (ref->trajectory.empty()) {
    *error = path + ": none of its " + std::to_string(scans.size()) +
             " FLASER scans has the ranges of a scan in the bag (another log?)";
    return false;
  }
  return true;
}

struct Score {
  int paired = 0;
  mbot::eval::AteResult ate;
  mbot::eval::RelativeErrorResult rel;
  std::vector<mbot::eval::Relation> relations;  // those scored
};

Score score(const mbot::eval::Trajectory& estimate, const mbot::eval::Trajectory& reference,
            const std::vector<mbot::eval::Relation>* relations, double max_dt_s) {
  Score s;
  const std::vector<mbot::eval::PosePair> pairs =
      mbot::eval::associate(estimate, reference, max_dt_s);
  std::vector<Pose2D> est, ref;
  mbot::eval::Trajectory paired_ref;
  for (const auto& p : pairs) {
    est.push_back(estimate[p.estimate].pose);
    ref.push_back(reference[p.reference].pose);
    paired_ref.push_back(reference[p.reference]);
  }
  s.paired = static_cast<int>(pairs.size());
  s.ate = mbot::eval::absoluteTrajectoryError(est, ref, true);
  // Default relations: consecutive reference poses that have an estimate pose.
  const std::vector<mbot::eval::Relation> consecutive =
      relations ? std::vector<mbot::eval::Relation>()
                : mbot::eval::consecutiveRelations(paired_ref);
  s.relations = relations ? *relations : consecutive;
  s.rel = mbot::eval::relativePoseError(estimate, s.relations, max_dt_s);
  return s;
}

// A processed scan's hit points (body frame, de-skewed), for --reference-check.
struct ScanPoints {
  double stamp_s = 0.0;
  std::vector<mbot::slam::Point2> points;
};

struct ReferenceCheck {
  int relations = 0;  // with a scan at both ends
  int matched = 0;    // of them, scan-to-scan matches that fit well (the hat's pairs)
  mbot::eval::ThreeCorneredHat hat;  // a = reference, b = SLAM, c = scan-to-scan
};

// --reference-check (see the header).
ReferenceCheck checkReference(const mbot::eval::Trajectory& estimate,
                              const std::vector<mbot::eval::Relation>& relations,
                              const std::vector<ScanPoints>& scans, double max_dt_s) {
  ReferenceCheck out;
  // The scans' stamps as a trajectory, so that nearestSample() finds them as it finds poses.
  mbot::eval::Trajectory scan_times;
  for (const ScanPoints& s : scans) scan_times.push_back({s.stamp_s, Pose2D{}});
  mbot::slam::ScanMatcher matcher{mbot::slam::ScanMatcherOptions{}};
  std::vector<Pose2D> ref, slam, direct;
  for (const mbot::eval::Relation& rel : relations) {
    const long a = mbot::eval::nearestSample(estimate, rel.t1, max_dt_s);
    const long b = mbot::eval::nearestSample(estimate, rel.t2, max_dt_s);
    const long sa = mbot::eval::nearestSample(scan_times, rel.t1, max_dt_s);
    const long sb = mbot::eval::nearestSample(scan_times, rel.t2, max_dt_s);
    if (a < 0 || b < 0 || sa < 0 || sb < 0 || scans[sa].points.size() < 20 ||
        scans[sb].points.size() < 20) {
      continue;
    }
    ++out.relations;
    const Pose2D est = mbot::geometry::between(estimate[a].pose, estimate[b].pose);
    // A local fit from each of the two motions, the better kept: a search over a window would
    // slide along a corridor to a door that looks like the one before (a corridor aliases),
    // which neither the reference nor the SLAM does.
    matcher.setReference(scans[sa].points);
    mbot::slam::RefineResult fit;
    for (const Pose2D& start : {est, rel.delta}) {
      const mbot::slam::RefineResult f =
          matcher.refine(scans[sb].points, start, mbot::slam::RefineOptions{});
      if (f.valid &&
          (!fit.valid || f.inlier_fraction > fit.inlier_fraction + 1e-9 ||
           (std::abs(f.inlier_fraction - fit.inlier_fraction) <= 1e-9 && f.rms_m < fit.rms_m))) {
        fit = f;
      }
    }
    if (!fit.valid || fit.inlier_fraction < 0.85 || fit.rms_m > 0.03) continue;
    ref.push_back(rel.delta);
    slam.push_back(est);
    direct.push_back(fit.pose);
  }
  out.matched = static_cast<int>(ref.size());
  out.hat = mbot::eval::threeCorneredHat(ref, slam, direct);
  return out;
}

std::string referenceCheckJson(const ReferenceCheck& c) {
  auto rms = [](double var) { return var >= 0.0 ? jsonNumber(std::sqrt(var)) : "null"; };
  std::ostringstream o;
  o << "{\"relations\": " << c.relations << ", \"matched\": " << c.matched
    << ", \"mean_reference_slam_m\": " << jsonNumber(c.hat.mean_ab_m)
    << ", \"mean_reference_scan_m\": " << jsonNumber(c.hat.mean_ac_m)
    << ", \"mean_slam_scan_m\": " << jsonNumber(c.hat.mean_bc_m)
    << ", \"var_reference_m2\": " << jsonNumber(c.hat.var_a_m2)
    << ", \"var_slam_m2\": " << jsonNumber(c.hat.var_b_m2)
    << ", \"var_scan_m2\": " << jsonNumber(c.hat.var_c_m2)
    << ", \"rms_reference_m\": " << rms(c.hat.var_a_m2)
    << ", \"rms_slam_m\": " << rms(c.hat.var_b_m2) << ", \"rms_scan_m\": " << rms(c.hat.var_c_m2)
    << "}";
  return o.str();
}

std::string scoreJson(const Score& s) {
  std::ostringstream o;
  o << "{\"paired_poses\": " << s.paired
    << ", \"ate_rmse_m\": " << (s.paired ? jsonNumber(s.ate.rmse_m) : "null")
    << ", \"ate_mean_m\": " << (s.paired ? jsonNumber(s.ate.mean_m) : "null")
    << ", \"ate_max_m\": " << (s.paired ? jsonNumber(s.ate.max_m) : "null")
    << ", \"ate_heading_rmse_rad\": " << (s.paired ? jsonNumber(s.ate.heading_rmse_rad) : "null")
    << ", \"relations\": " << s.rel.relations << ", \"relations_unmatched\": " << s.rel.unmatched
    << ", \"rel_trans_mean_m\": " << (s.rel.relations ? jsonNumber(s.rel.trans_mean_m) : "null")
    << ", \"rel_trans_std_m\": " << (s.rel.relations ? jsonNumber(s.rel.trans_std_m) : "null")
    << ", \"rel_rot_mean_deg\": "
    << (s.rel.relations ? jsonNumber(s.rel.rot_mean_rad * 180.0 / M_PI) : "null")
    << ", \"rel_rot_std_deg\": "
    << (s.rel.relations ? jsonNumber(s.rel.rot_std_rad * 180.0 / M_PI) : "null")
    << ", \"rel_trans_sq_mean_m2\": "
    << (s.rel.relations ? jsonNumber(s.rel.trans_sq_mean_m2) : "null")
    << ", \"rel_rot_sq_mean_deg2\": "
    << (s.rel.relations ? jsonNumber(s.rel.rot_sq_mean_rad2 * std::pow(180.0 / M_PI, 2)) : "null")
    << "}";
  return o.str();
}

void printScoreRow(const char* name, const Score& s) {
  auto num = [](bool ok, double v, const char* fmt) {
    char b[32];
    if (!ok) return std::string("-");
    std::snprintf(b, sizeof(b), fmt, v);
    return std::string(b);
  };
  std::printf("  %-9s %7d %10s %10s %10s %10d %18s %18s\n", name, s.paired,
              num(s.paired, s.ate.rmse_m, "%.4f").c_str(),
              num(s.paired, s.ate.mean_m, "%.4f").c_str(),
              num(s.paired, s.ate.max_m, "%.4f").c_str(), s.rel.relations,
              (num(s.rel.relations, s.rel.trans_mean_m, "%.4f") + " +- " +
               num(s.rel.relations, s.rel.trans_std_m, "%.3f"))
                  .c_str(),
              (num(s.rel.relations, s.rel.rot_mean_rad * 180.0 / M_PI, "%.3f") + " +- " +
               num(s.rel.relations, s.rel.rot_std_rad * 180.0 / M_PI, "%.2f"))
                  .c_str());
}

// --graph-set: the numeric and boolean fields of PoseGraphBackendOptions by name.
bool setGraphOptions(const std::map<std::string, std::string>& sets,
                     mbot::slam::PoseGraphBackendOptions* o, std::string* error) {
  std::map<std::string, double*> doubles = {
      {"keyframe_min_dist_m", &o->keyframe_min_dist_m},
      {"keyframe_min_angle_rad", &o->keyframe_min_angle_rad},
      {"point_spacing_m", &o->point_spacing_m},
      {"odom_sigma_xy_m", &o->odom_sigma_xy_m},
      {"odom_sigma_xy_per_m", &o->odom_sigma_xy_per_m},
      {"odom_sigma_theta_rad", &o->odom_sigma_theta_rad},
      {"odom_sigma_theta_per_rad", &o->odom_sigma_theta_per_rad},
      {"odom_sigma_theta_per_m", &o->odom_sigma_theta_per_m},
      {"local_search_xy_m", &o->local_search_xy_m},
      {"local_search_theta_rad", &o->local_search_theta_rad},
      {"local_min_score", &o->local_min_score},
      {"local_query_spacing_m", &o->local_query_spacing_m},
      {"local_override_margin", &o->local_override_margin},
      {"local_min_margin", &o->local_min_margin},
      {"local_ambiguity_xy_m", &o->local_ambiguity_xy_m},
      {"local_ambiguity_theta_rad", &o->local_ambiguity_theta_rad},
      {"local_sigma_xy_m", &o->local_sigma_xy_m},
      {"local_sigma_theta_rad", &o->local_sigma_theta_rad},
      {"loop_min_travel_m", &o->loop_min_travel_m},
      {"loop_search_xy_m", &o->loop_search_xy_m},
      {"loop_search_xy_per_m", &o->loop_search_xy_per_m},
      {"loop_search_max_xy_m", &o->loop_search_max_xy_m},
      {"loop_search_theta_rad", &o->loop_search_theta_rad},
      {"loop_search_theta_per_m", &o->loop_search_theta_per_m},
      {"loop_search_max_theta_rad", &o->loop_search_max_theta_rad},
      {"loop_min_score", &o->loop_min_score},
      {"loop_min_margin", &o->loop_min_margin},
      {"loop_agree_xy_m", &o->loop_agree_xy_m},
      {"loop_agree_theta_rad", &o->loop_agree_theta_rad},
      {"loop_ambiguity_xy_m", &o->loop_ambiguity_xy_m},
      {"loop_ambiguity_theta_rad", &o->loop_ambiguity_theta_rad},
      {"loop_sigma_xy_m", &o->loop_sigma_xy_m},
      {"loop_sigma_theta_rad", &o->loop_sigma_theta_rad},
      {"loop_max_error_sigmas", &o->loop_max_error_sigmas},
      {"matcher_resolution_m", &o->matcher.resolution_m},
      {"matcher_sigma_m", &o->matcher.sigma_m},
      {"matcher_angle_step_rad", &o->matcher.angle_step_rad},
      {"matcher_normal_radius_m", &o->matcher.normal_radius_m},
      {"matcher_angle_step_cells", &o->matcher.angle_step_cells},
      {"refine_min_inliers", &o->refine_min_inliers},
      {"local_agree_xy_m", &o->local_agree_xy_m},
      {"local_fuse_gate", &o->local_fuse_gate},
      {"local_keep_rms_ratio", &o->local_keep_rms_ratio},
      {"local_agree_theta_rad", &o->local_agree_theta_rad},
      {"refiner_point_weight", &o->refiner.point_weight},
      {"fit_covariance_scale", &o->fit_covariance_scale},
      {"fit_sigma_min_xy_m", &o->fit_sigma_min_xy_m},
      {"fit_sigma_min_theta_rad", &o->fit_sigma_min_theta_rad},
      {"refiner_max_correspondence_m", &o->refiner.max_correspondence_m},
      {"refiner_huber_m", &o->refiner.huber_m},
      {"loss_scale", &o->optimizer.loss_scale},
      {"initial_loss_scale", &o->optimizer.initial_loss_scale}};
  std::map<std::string, int*> ints = {{"local_match_keyframes", &o->local_match_keyframes},
                                      {"loop_check_every", &o->loop_check_every},
                                      {"loop_max_candidates", &o->loop_max_candidates},
                                      {"submap_keyframes", &o->submap_keyframes},
                                      {"query_keyframes", &o->query_keyframes},
                                      {"optimize_every_keyframes", &o->optimize_every_keyframes},
                                      {"matcher_coarse_factor", &o->matcher.coarse_factor},
                                      {"max_iterations", &o->optimizer.max_iterations},
                                      {"refiner_max_iterations", &o->refiner.max_iterations}};
  for (const auto& kv : sets) {
    const std::string& key = kv.first;
    char* end = nullptr;
    const std::map<std::string, bool*> flags = {{"loop_closure", &o->loop_closure},
                                                {"local_match", &o->local_match},
                                                {"local_use_odometry", &o->local_use_odometry},
                                                {"refine", &o->refine},
                                                {"refine_loop", &o->refine_loop},
                                                {"loop_add_agreeing", &o->loop_add_agreeing}};
    if (flags.count(key)) {
      if (kv.second != "true" && kv.second != "false") {
        *error = "--graph-set " + key + " wants true or false";
        return false;
      }
      *flags.at(key) = kv.second == "true";
    } else if (doubles.count(key)) {
      *doubles[key] = std::strtod(kv.second.c_str(), &end);
    } else if (ints.count(key)) {
      *ints[key] = static_cast<int>(std::strtol(kv.second.c_str(), &end, 10));
    } else {
      *error = "--graph-set: unknown key '" + key + "'";
      return false;
    }
    if (end != nullptr && (end == kv.second.c_str() || *end != '\0')) {
      *error = "--graph-set " + key + ": not a number: '" + kv.second + "'";
      return false;
    }
  }
  *error = o->validate("--graph-set ");
  return error->empty();
}

class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO)) {}
  void show(double fraction, int scans) {
    if (!enabled_) return;
    const int percent = static_cast<int>(fraction * 100.0);
    if (percent == last_) return;
    last_ = percent;
    const int bar = percent / 4;
    std::fprintf(stderr, "\r[%-25s] %3d%%  %d scans", std::string(bar, '#').c_str(), percent,
                 scans);
    std::fflush(stderr);
  }
  void done() {
    if (enabled_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_;
  int last_ = -1;
};

int run(const Args& args) {
  // Parameters: defaults, then the YAML files (in order), then --set.
  std::map<std::string, std::string> values;
  std::string error;
  for (const std::string& config : args.configs) {
    if (!mbot_slam::readFlatYaml(config, &values, &error)) {
      std::cerr << "slam_offline: " << error << "\n";
      return 1;
    }
  }
  for (const auto& kv : args.sets) values[kv.first] = kv.second;

  // Open the bags; find the ground truth first, so the map frame can be anchored on it.
  std::vector<std::unique_ptr<rosbag::Bag>> bags;
  try {
    for (const std::string& path : args.bags) {
      bags.push_back(std::make_unique<rosbag::Bag>(path, rosbag::bagmode::Read));
    }
  } catch (const std::exception& e) {
    std::cerr << "slam_offline: cannot read bag: " << e.what() << "\n";
    return 1;
  }
  std::vector<std::string> topics = {"/tf", "/tf_static", args.scan_topic};
  for (const std::string& t : args.truth_topics) topics.push_back(t);
  rosbag::View view;
  for (const auto& bag : bags) view.addQuery(*bag, rosbag::TopicQuery(topics));
  if (view.size() == 0) {
    std::cerr << "slam_offline: the bags have none of the topics /tf, /tf_static, "
              << args.scan_topic << "\n";
    return 1;
  }
  Track truth;
  rosbag::View truth_view;
  for (const auto& bag : bags) truth_view.addQuery(*bag, rosbag::TopicQuery(args.truth_topics));
  for (const rosbag::MessageInstance& m : truth_view) {
    nav_msgs::Odometry::ConstPtr odom = m.instantiate<nav_msgs::Odometry>();
    if (odom) {
      const auto& p = odom->pose.pose;
      truth.add(odom->header.stamp.toSec(), {p.position.x, p.position.y, yawOf(p.orientation)});
    }
  }
  if (args.anchor && !truth.empty()) {
    const Pose2D& g = truth.front();
    for (const auto& kv : std::map<std::string, double>{
             {"initial_x_m", g.x}, {"initial_y_m", g.y}, {"initial_yaw_rad", g.theta}}) {
      values[kv.first] = jsonNumber(kv.second);
    }
  }

  std::vector<mbot::eval::Relation> relations;
  if (!args.relations.empty()) {
    std::string text;
    if (!readText(args.relations, &text, &error)) {
      std::cerr << "slam_offline: --relations: " << error << "\n";
      return 1;
    }
    std::istringstream in(text);
    if (!mbot::eval::readRelations(in, args.relations, &relations, &error)) {
      std::cerr << "slam_offline: --relations: " << error << "\n";
      return 1;
    }
  }
  if (!args.reference.empty() && !std::ifstream(args.reference)) {
    std::cerr << "slam_offline: --reference: cannot read " << args.reference << "\n";
    return 1;
  }

  mbot_slam::SlamNodeOptions options;
  if (!mbot_slam::setParamsFromText(values, false, &options, &error)) {
    std::cerr << "slam_offline: " << error << "\n";
    return 1;
  }
  error = options.finalize();
  if (!error.empty()) {
    std::cerr << "slam_offline: " << error << "\n";
    return 1;
  }

  tf2::BufferCore tf(ros::Duration(30.0));
  // Offline nothing is real time: scans wait for their odometry as long as the bag needs.
  options.scan_queue_size = std::max(options.scan_queue_size, 100000);
  std::unique_ptr<mbot::slam::PoseGraphBackend> backend;
  // The back end: --backend, else the config's `backend`; its options the config's graph/ keys
  // (as the node reads them), then --graph-set.
  const std::string backend_name = args.backend.empty() ? options.backend : args.backend;
  if (backend_name == "graph") {
    mbot::slam::PoseGraphBackendOptions graph_options = options.graph;
    if (!setGraphOptions(args.graph_sets, &graph_options, &error)) {
      std::cerr << "slam_offline: " << error << "\n";
      return 1;
    }
    backend = std::make_unique<mbot::slam::PoseGraphBackend>(graph_options);
  } else if (!args.graph_sets.empty()) {
    std::cerr << "slam_offline: --graph-set needs --backend graph\n";
    return 1;
  }
  std::unique_ptr<mbot_slam::SlamPipeline> pipeline;
  try {
    pipeline = std::make_unique<mbot_slam::SlamPipeline>(options, &tf);
  } catch (const std::exception& e) {
    std::cerr << "slam_offline: " << e.what() << "\n";
    return 1;
  }
  if (options.slam.mode == mbot::slam::SlamMode::kLocalization) {
    mbot::common::OccupancyMap map;
    if (!mbot::common::loadMap(options.map_file, &map, &error) ||
        !pipeline->slam().setKnownMap(map, &error)) {
      std::cerr << "slam_offline: map_file '" << options.map_file << "': " << error << "\n";
      return 1;
    }
  }

  const std::string dir = args.out_dir;
  if (std::system(("mkdir -p '" + dir + "'").c_str()) != 0) {
    std::cerr << "slam_offline: cannot create " << dir << "\n";
    return 1;
  }
  // With the back end, the front end's trajectory goes beside the optimised one.
  std::ofstream traj(dir + (backend ? "/trajectory_frontend.tum" : "/trajectory.tum"));
  std::ofstream odom_out(dir + "/odometry.tum");
  std::ofstream truth_out;
  if (!truth.empty()) truth_out.open(dir + "/ground_truth.tum");
  if (!traj || !odom_out) {
    std::cerr << "slam_offline: cannot write into " << dir << "\n";
    return 1;
  }
  for (std::ofstream* f : {&traj, &odom_out, &truth_out}) {
    if (f->is_open()) *f << "# t x y z qx qy qz qw (map frame; slam_offline)\n";
  }

  const double bag_start = view.getBeginTime().toSec();
  const double bag_end = view.getEndTime().toSec();
  int scans = 0, dropped = 0, errors_n = 0;
  double sq_sum = 0.0, max_err = 0.0, final_err = NAN, final_heading = NAN;
  double update_sum = 0.0, update_max = 0.0;
  std::vector<double> update_times;
  bool have_odom_anchor = false;
  Pose2D odom_anchor;  // world <- odom
  std::map<std::string, int> drop_reasons;
  double graph_wall_s = 0.0;  // back end: addScan, finish and the map rebuild
  Progress progress(!args.quiet);
  mbot::eval::Trajectory slam_track, odom_track, truth_track;
  std::vector<BagScan> bag_scans;
  std::vector<ScanPoints> scan_points;  // --reference-check
  double key_no_return_m = NAN;         // the first scan's range_max
  // The newest two odom -> base transforms, for extrapolating past the bag's end.
  std::vector<geometry_msgs::TransformStamped> last_odom;
  double extrapolated_from_s = INFINITY;
  int extrapolated = 0;
  int map_limited = 0;  // scans clipped at max_map_size_m (or a fixed grid's edge)

  auto on_outcome = [&](const mbot_slam::ScanOutcome& o) {
    if (!o.processed) {
      ++dropped;
      ++drop_reasons[o.dropped_reason.substr(0, o.dropped_reason.find(" ("))];
      return;
    }
    ++scans;
    update_sum += o.update_wall_s;
    update_max = std::max(update_max, o.update_wall_s);
    update_times.push_back(o.update_wall_s);
    const Pose2D& pose = o.update.pose;
    writeTum(traj, o.stamp_s, pose);
    slam_track.push_back({o.stamp_s, pose});
    if (args.reference_check) {
      ScanPoints sp;
      sp.stamp_s = o.stamp_s;
      for (const mbot::common::LaserRay& r : pipeline->lastRays().rays) {
        if (r.hit) sp.points.push_back({r.end_x, r.end_y});
      }
      scan_points.push_back(std::move(sp));
    }
    if (backend) {
      const auto graph_start = std::chrono::steady_clock::now();
      backend->addScan(o.stamp_s, pose, pipeline->lastRays(), &o.odom);
      graph_wall_s +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - graph_start).count();
    }
    if (std::isfinite(extrapolated_from_s)) ++extrapolated;  // processed in the final flush
    if (o.update.map_limit_reached) ++map_limited;
    Pose2D g;
    const bool have_truth = !truth.empty() && truth.at(o.stamp_s, &g);
    if (!have_odom_anchor) {
      odom_anchor = mbot::geometry::compose(have_truth ? g : pose, mbot::geometry::inverse(o.odom));
      have_odom_anchor = true;
    }
    writeTum(odom_out, o.stamp_s, mbot::geometry::compose(odom_anchor, o.odom));
    odom_track.push_back({o.stamp_s, mbot::geometry::compose(odom_anchor, o.odom)});
    if (have_truth) {
      writeTum(truth_out, o.stamp_s, g);
      truth_track.push_back({o.stamp_s, g});
      const double err = std::hypot(pose.x - g.x, pose.y - g.y);
      sq_sum += err * err;
      ++errors_n;
      max_err = std::max(max_err, err);
      final_err = err;
      final_heading = std::abs(mbot::geometry::wrapAngle(pose.theta - g.theta));
    }
  };

  const auto wall_start = std::chrono::steady_clock::now();
  const std::string authority = "bag";
  for (const rosbag::MessageInstance& m : view) {
    const std::string& topic = m.getTopic();
    const double t = m.getTime().toSec();
    if (topic == "/tf" || topic == "/tf_static") {
      tf2_msgs::TFMessage::ConstPtr msg = m.instantiate<tf2_msgs::TFMessage>();
      if (!msg) continue;
      for (const geometry_msgs::TransformStamped& ts : msg->transforms) {
        // A bag from a run that already had SLAM or a static map -> odom must not fight ours.
        if (ts.child_frame_id == options.odom_frame) continue;
        if (topic == "/tf" && ts.header.frame_id == options.odom_frame &&
            ts.child_frame_id == options.base_frame &&
            (last_odom.empty() || ts.header.stamp > last_odom.back().header.stamp)) {
          last_odom.push_back(ts);
          if (last_odom.size() > 2) last_odom.erase(last_odom.begin());
        }
        try {
          tf.setTransform(ts, authority, topic == "/tf_static");
        } catch (const std::exception&) {
          // tf2 rejects NaN or malformed transforms; skip them.
        }
      }
    } else if (topic == args.scan_topic) {
      sensor_msgs::LaserScan::ConstPtr scan = m.instantiate<sensor_msgs::LaserScan>();
      // No clock offline: the scan's own fields and the stamp order are checked.
      if (scan) {
        if (!std::isfinite(key_no_return_m)) key_no_return_m = scan->range_max;
        bag_scans.push_back(
            {scan->header.stamp.toSec(), mbot::eval::scanKey(scan->ranges, key_no_return_m)});
        const mbot::slam::ScanAdmission a = pipeline->addScan(*scan, std::nan(""));
        if (!a.accepted()) {
          ++dropped;
          ++drop_reasons["refused: " + a.reason.substr(0, a.reason.find(' '))];
        }
      }
    } else {
      continue;
    }
    pipeline->process(t, false, on_outcome);
    progress.show(bag_end > bag_start ? (t - bag_start) / (bag_end - bag_start) : 1.0, scans);
  }
  // The end of the bag: odometry extrapolated for at most scan_wait_s (see the header).
  if (!last_odom.empty() && pipeline->queued() > 0) {
    const geometry_msgs::TransformStamped& b = last_odom.back();
    const double tb = b.header.stamp.toSec();
    auto pose_of = [](const geometry_msgs::TransformStamped& t) {
      return Pose2D{t.transform.translation.x, t.transform.translation.y,
                    yawOf(t.transform.rotation)};
    };
    Pose2D step;  // per second, in the body frame of the last transform
    if (last_odom.size() == 2) {
      const double dt = tb - last_odom.front().header.stamp.toSec();
      if (dt > 0.0 && dt <= 1.0) {
        const Pose2D d = mbot::geometry::between(pose_of(last_odom.front()), pose_of(b));
        step = {d.x / dt, d.y / dt, d.theta / dt};
      }
    }
    const double h = options.scan_wait_s;
    const Pose2D e = mbot::geometry::compose(pose_of(b), {step.x * h, step.y * h, step.theta * h});
    geometry_msgs::TransformStamped x = b;
    x.header.stamp = ros::Time(tb + h);
    x.transform.translation.x = e.x;
    x.transform.translation.y = e.y;
    x.transform.rotation.x = 0.0;
    x.transform.rotation.y = 0.0;
    x.transform.rotation.z = std::sin(e.theta / 2.0);
    x.transform.rotation.w = std::cos(e.theta / 2.0);
    try {
      tf.setTransform(x, "slam_offline end-of-bag extrapolation", false);
      extrapolated_from_s = tb;
    } catch (const std::exception&) {
    }
  }
  pipeline->process(0.0, true, on_outcome);
  progress.done();
  double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  mbot::common::OccupancyMap map = pipeline->slam().map();
  if (backend) {
    const auto graph_start = std::chrono::steady_clock::now();
    backend->finish();
    if (map.width > 0 && !mbot::common::saveMap(dir + "/map_frontend.yaml", map, &error)) {
      std::cerr << "slam_offline: " << error << "\n";
      return 1;
    }
    if (pipeline->slam().grid()) {
      // The front end's initial grid, grown as the front end's may (max_map_size_m), to hold
      // the keyframes at their optimised poses.
      const mbot::slam::SlamSystemOptions& so = options.slam;
      mbot::common::GridGrowthOptions growth;
      const double res = so.grid.resolution_m;
      growth.max_width_cells = std::max(
          so.grid.width_cells, static_cast<int>(std::floor(so.max_map_size_m / res + 1e-6)));
      growth.max_height_cells = std::max(
          so.grid.height_cells, static_cast<int>(std::floor(so.max_map_size_m / res + 1e-6)));
      growth.margin_cells = static_cast<int>(std::ceil(so.map_grow_margin_m / res));
      map = backend->rebuildMap(so.grid, so.mapper, so.max_map_size_m > 0.0 ? &growth : nullptr)
                ->toOccupancyMap();
    }
    // The optimised trajectory replaces the front end's in trajectory.tum and in the errors.
    std::ofstream graph_traj(dir + "/trajectory.tum");
    graph_traj << "# t x y z qx qy qz qw (map frame; slam_offline --backend graph)\n";
    sq_sum = 0.0;
    max_err = 0.0;
    errors_n = 0;
    slam_track.clear();
    for (const mbot::slam::StampedPose& p : backend->trajectory()) {
      writeTum(graph_traj, p.stamp_s, p.pose);
      slam_track.push_back({p.stamp_s, p.pose});
      Pose2D g;
      if (!truth.empty() && truth.at(p.stamp_s, &g)) {
        const double err = std::hypot(p.pose.x - g.x, p.pose.y - g.y);
        sq_sum += err * err;
        ++errors_n;
        max_err = std::max(max_err, err);
        final_err = err;
        final_heading = std::abs(mbot::geometry::wrapAngle(p.pose.theta - g.theta));
      }
    }
    std::ofstream graph_json(dir + "/graph.json");
    const mbot::slam::BackendStats& st = backend->stats();
    graph_json << "{\n  \"keyframes\": " << st.keyframes
               << ",\n  \"local_matches\": " << st.local_matches
               << ",\n  \"local_fallbacks\": " << st.local_fallbacks
               << ",\n  \"local_agreeing\": " << st.local_agreeing
               << ",\n  \"local_fused\": " << st.local_fused
               << ",\n  \"local_wall_s\": " << jsonNumber(st.local_wall_s)
               << ",\n  \"loop_tries\": " << st.loop_tries
               << ",\n  \"closures\": " << st.closures_accepted
               << ",\n  \"closures_removed\": " << st.closures_removed
               << ",\n  \"closures_ambiguous\": " << st.closures_ambiguous
               << ",\n  \"closures_agreeing\": " << st.closures_agreeing
               << ",\n  \"refinements\": " << st.refinements
               << ",\n  \"optimizations\": " << st.optimizations
               << ",\n  \"match_wall_s\": " << jsonNumber(st.match_wall_s)
               << ",\n  \"optimize_wall_s\": " << jsonNumber(st.optimize_wall_s)
               << ",\n  \"keyframe_poses\": [";
    const auto kf = backend->keyframePoses();
    for (size_t i = 0; i < kf.size(); ++i) {
      graph_json << (i ? ", " : "") << "[" << jsonNumber(kf[i].x) << ", " << jsonNumber(kf[i].y)
                 << ", " << jsonNumber(kf[i].theta) << "]";
    }
    graph_json << "],\n  \"closure_edges\": [";
    const auto cl = backend->closures();
    for (size_t i = 0; i < cl.size(); ++i) {
      graph_json << (i ? ", " : "") << "[" << cl[i].first << ", " << cl[i].second << "]";
    }
    graph_json << "]\n}\n";
    graph_wall_s +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - graph_start).count();
  }
  if (map.width > 0 && !mbot::common::saveMap(dir + "/map.yaml", map, &error)) {
    std::cerr << "slam_offline: " << error << "\n";
    return 1;
  }

  // Scores against the reference (--reference, else the bag's ground truth).
  Reference reference;
  bool scored = false;
  Score slam_score, odom_score;
  ReferenceCheck reference_check;
  bool checked = false;
  if (!args.reference.empty()) {
    if (!loadReference(args.reference, bag_scans, key_no_return_m, &reference, &error)) {
      std::cerr << "slam_offline: --reference: " << error << "\n";
      return 1;
    }
  } else if (!truth_track.empty()) {
    reference.kind = "the bag's ground truth";
    reference.trajectory = truth_track;
  }
  if (!reference.trajectory.empty() || !relations.empty()) {
    const auto* rel = relations.empty() ? nullptr : &relations;
    slam_score = score(slam_track, reference.trajectory, rel, args.reference_max_dt_s);
    odom_score = score(odom_track, reference.trajectory, rel, args.reference_max_dt_s);
    scored = true;
    if (args.reference_check && !args.reference.empty()) {
      std::sort(scan_points.begin(), scan_points.end(),
                [](const ScanPoints& x, const ScanPoints& y) { return x.stamp_s < y.stamp_s; });
      reference_check =
          checkReference(slam_track, slam_score.relations, scan_points, args.reference_max_dt_s);
      checked = true;
    }
    // For plots (eval_slam.py): the reference, and both estimates laid on it by their alignment.
    if (!args.reference.empty() && !reference.trajectory.empty()) {
      std::ofstream ref_out(dir + "/reference.tum"), slam_al(dir + "/trajectory_aligned.tum"),
          odom_al(dir + "/odometry_aligned.tum");
      ref_out << "# t x y z qx qy qz qw (reference " << args.reference << ")\n";
      for (const auto& r : reference.trajectory) writeTum(ref_out, r.t, r.pose);
      slam_al << "# SLAM poses after the ATE alignment onto reference.tum\n";
      for (const auto& e : slam_track) {
        writeTum(slam_al, e.t, mbot::geometry::compose(slam_score.ate.alignment, e.pose));
      }
      odom_al << "# odometry after the ATE alignment onto reference.tum\n";
      for (const auto& e : odom_track) {
        writeTum(odom_al, e.t, mbot::geometry::compose(odom_score.ate.alignment, e.pose));
      }
    }
  }

  // The back end's final optimisation and map rebuild count in the wall time.
  if (backend) {
    wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  }
  std::sort(update_times.begin(), update_times.end());
  const double p95 = update_times.empty() ? NAN : update_times[update_times.size() * 95 / 100];
  const double rmse = errors_n > 0 ? std::sqrt(sq_sum / errors_n) : NAN;
  const double duration = bag_end - bag_start;
  std::ofstream metrics(dir + "/metrics.json");
  metrics << "{\n  \"bags\": [";
  for (size_t i = 0; i < args.bags.size(); ++i) {
    metrics << (i ? ", " : "") << jsonString(args.bags[i]);
  }
  metrics << "],\n"
          << "  \"mode\": " << jsonString(options.mode) << ",\n"
          << "  \"backend\": " << jsonString(backend_name) << ",\n"
          << "  \"backend_wall_s\": " << jsonNumber(backend ? graph_wall_s : 0.0) << ",\n"
          << "  \"scans\": " << scans << ",\n"
          << "  \"scans_dropped\": " << dropped << ",\n"
          << "  \"ground_truth_samples\": " << errors_n << ",\n"
          << "  \"rmse_m\": " << jsonNumber(rmse) << ",\n"
          << "  \"max_error_m\": " << (errors_n ? jsonNumber(max_err) : "null") << ",\n"
          << "  \"final_error_m\": " << jsonNumber(final_err) << ",\n"
          << "  \"final_heading_error_rad\": " << jsonNumber(final_heading) << ",\n"
          << "  \"bag_duration_s\": " << jsonNumber(duration) << ",\n"
          << "  \"wall_time_s\": " << jsonNumber(wall_s) << ",\n"
          << "  \"real_time_factor\": " << jsonNumber(wall_s > 0 ? duration / wall_s : NAN) << ",\n"
          << "  \"mean_update_ms\": " << jsonNumber(scans ? 1e3 * update_sum / scans : NAN) << ",\n"
          << "  \"p95_update_ms\": " << jsonNumber(1e3 * p95) << ",\n"
          << "  \"max_update_ms\": " << jsonNumber(1e3 * update_max) << ",\n"
          << "  \"particles\": " << options.slam.filter.num_particles << ",\n"
          << "  \"scans_on_extrapolated_odometry\": " << extrapolated << ",\n"
          << "  \"scans_beyond_map_limit\": " << map_limited << ",\n";
  if (scored) {
    metrics << "  \"reference\": {\"file\": "
            << jsonString(args.reference.empty() ? "" : args.reference)
            << ", \"kind\": " << jsonString(reference.kind)
            << ", \"poses\": " << reference.trajectory.size()
            << ", \"carmen_scans\": " << reference.carmen_scans
            << ", \"carmen_scans_unmatched\": " << reference.unmatched
            << ", \"relations_file\": " << jsonString(args.relations)
            << ", \"max_dt_s\": " << jsonNumber(args.reference_max_dt_s) << "},\n"
            << "  \"score_slam\": " << scoreJson(slam_score) << ",\n"
            << "  \"score_odometry\": " << scoreJson(odom_score) << ",\n";
    if (checked) {
      metrics << "  \"reference_check\": " << referenceCheckJson(reference_check) << ",\n";
    }
  }
  metrics << "  \"params\": {";
  bool first = true;
  for (const auto& kv : mbot_slam::paramsAsText(options)) {
    metrics << (first ? "\n" : ",\n") << "    " << jsonString(kv.first) << ": "
            << jsonString(kv.second);
    first = false;
  }
  metrics << "\n  }\n}\n";

  if (!args.quiet) {
    std::printf(
        "slam_offline: %d scans (%d dropped) of %.1f s in %.2f s wall: %.1fx real time, "
        "update mean %.3f ms, p95 %.3f ms\n",
        scans, dropped, duration, wall_s, wall_s > 0 ? duration / wall_s : 0.0,
        scans ? 1e3 * update_sum / scans : 0.0, 1e3 * p95);
    for (const auto& kv : drop_reasons) {
      std::printf("slam_offline: dropped %d: %s\n", kv.second, kv.first.c_str());
    }
    if (errors_n > 0) {
      std::printf(
          "slam_offline: error vs ground truth: RMSE %.4f m, max %.4f m, final %.4f m, "
          "final heading %.4f rad\n",
          rmse, max_err, final_err, final_heading);
    } else {
      std::printf("slam_offline: no ground truth in the bag: no errors computed\n");
    }
    if (map_limited > 0) {
      std::printf(
          "slam_offline: ERROR: %d scan(s) reached beyond the largest map allowed "
          "(max_map_size_m, 0 = fixed grid): what lies beyond is NOT mapped\n",
          map_limited);
    }
    if (extrapolated > 0) {
      std::printf(
          "slam_offline: %d scan(s) at the end of the bag processed on odometry extrapolated "
          "past its last transform (at most scan_wait_s = %.2f s)\n",
          extrapolated, options.scan_wait_s);
    }
    if (scored) {
      std::printf("slam_offline: score against %s%s%s: %zu reference poses", reference.kind.c_str(),
                  args.reference.empty() ? "" : " ", args.reference.c_str(),
                  reference.trajectory.size());
      if (reference.carmen_scans > 0) {
        std::printf(" (%d of the log's %d scans matched in the bag by their ranges)",
                    reference.carmen_scans - reference.unmatched, reference.carmen_scans);
      }
      std::printf("; relative error over %s\n",
                  relations.empty() ? "consecutive reference poses"
                                    : ("the relations of " + args.relations).c_str());
      std::printf("  %-9s %7s %10s %10s %10s %10s %18s %18s\n", "estimate", "paired", "ATE rmse m",
                  "ATE mean m", "ATE max m", "relations", "rel trans m", "rel rot deg");
      printScoreRow("SLAM", slam_score);
      printScoreRow("odometry", odom_score);
      if (checked) {
        const mbot::eval::ThreeCorneredHat& h = reference_check.hat;
        auto rms = [](double var) { return var >= 0.0 ? std::sqrt(var) : NAN; };
        std::printf(
            "  reference check: %d of %d relations matched scan to scan; mean differences "
            "reference-SLAM %.4f, reference-scan %.4f, SLAM-scan %.4f m; own error (rms, "
            "three-cornered hat) reference %.4f, SLAM %.4f, scan-to-scan %.4f m\n",
            reference_check.matched, reference_check.relations, h.mean_ab_m, h.mean_ac_m,
            h.mean_bc_m, rms(h.var_a_m2), rms(h.var_b_m2), rms(h.var_c_m2));
      }
    }
    std::printf("slam_offline: wrote %s/{trajectory.tum,odometry.tum,map.yaml,metrics.json}\n",
                dir.c_str());
  }
  if (scans == 0) {
    std::cerr << "slam_offline: no scan could be processed\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  std::string error;
  if (!parseArgs(argc, argv, &args, &error)) {
    if (!error.empty()) std::cerr << "slam_offline: " << error << "\n";
    std::cerr << kUsage;
    return error.empty() ? 0 : 1;
  }
  return run(args);
}
