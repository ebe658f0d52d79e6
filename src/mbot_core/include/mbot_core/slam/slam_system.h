// The SLAM system of seed report II-B-3 (Fig. 5): Monte Carlo localization against an occupancy
// grid that is built from the localized poses, in one of three modes. ROS-free: the mbot_slam
// node and the offline bag runner both drive this class, so a bag replayed offline runs exactly
// the code the robot runs.
//
//   kSlam          every scan: MCL update against the map built so far (from the odometry
//                  increment since the last scan), then the scan is integrated into the map at
//                  the new estimate. The first scan is mapped at the initial pose.
//   kLocalization  MCL against a known map (setKnownMap()); the map never changes.
//   kMapping       no MCL: the pose is the initial pose composed with the odometry since the
//                  first scan (map = odom up to that offset), and every scan is mapped there.
//                  For checking odometry and the mapper, or mapping with a better pose source.
//
// Poses: `odom` is base_link in the odom frame at the scan's reference time (rays.stamp_s);
// the estimate is base_link in the map frame; mapToOdom() = estimate (+) odom^-1 (REP 105).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "mbot_core/common/laser_rays.h"
#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/slam/mapper.h"
#include "mbot_core/slam/particle_filter.h"
#include "mbot_core/slam/sensor_model.h"
#include "mbot_core/slam/slam_state.h"

namespace mbot::slam {

enum class SlamMode { kSlam, kLocalization, kMapping };
enum class SensorModelType { kSimplified, kGaussian };

// "slam" / "localization" / "mapping" and "simplified" / "gaussian"; false for other names.
bool parseSlamMode(const std::string& name, SlamMode* mode);
std::string slamModeName(SlamMode mode);
bool parseSensorModelType(const std::string& name, SensorModelType* type);
std::string sensorModelTypeName(SensorModelType type);

struct SlamSystemOptions {
  SlamMode mode = SlamMode::kSlam;
  // The grid being built (kSlam, kMapping): its initial size and placement.
  common::LogOddsGridOptions grid;
  // kSlam / kMapping: the grid grows (by whole cells, existing cells keep their world
  // position) when a scan's rays or the robot reach beyond it, up to max_map_size_m along each
  // axis, adding at least max(map_grow_margin_m, a quarter of its size) on the side that needs
  // it. 0 = fixed size (the grid never grows). When non-zero, at least the grid's own size.
  // Either way a scan reaching beyond the largest grid allowed is reported in
  // SlamUpdate::map_limit_reached (its rays are clipped).
  double max_map_size_m = 0.0;
  double map_grow_margin_m = 2.0;
  slam::MapperOptions mapper;
  ParticleFilterOptions filter;
  SensorModelType sensor_model = SensorModelType::kSimplified;
  SimplifiedLikelihoodFieldOptions simplified;
  GaussianLikelihoodFieldOptions gaussian;
  // Where the robot starts in the map frame, and the spread of the first particle cloud.
  geometry::Pose2D initial_pose;
  double initial_std_xy_m = 0.0;
  double initial_std_theta_rad = 0.0;
  // kLocalization: start uniformly over the known map's free space instead of at initial_pose.
  bool global_localization = false;
  // kSlam: scans are mapped only when the estimate moved this far since the last mapped scan
  // (0 = every scan, the seed's choice). Keeps a robot standing still from burning its own
  // noise into the map.
  double map_update_min_dist_m = 0.0;
  double map_update_min_angle_rad = 0.0;

  // Empty when valid, else a message naming the first bad field (prefix + field name).
  std::string validate(const std::string& prefix = "") const;
};

struct SlamUpdate {
  bool localized = false;  // MCL ran (kSlam / kLocalization, past the action model's gates)
  bool mapped = false;     // the scan was integrated into the map
  geometry::Pose2D pose;   // the estimate after this scan (map frame)
  UpdateResult filter;     // the MCL step's details (when localized)
  slam::ScanIntegrationStats mapping;
  // kSlam / kMapping: the grid grew for this scan (its size and origin changed).
  bool map_grew = false;
  // kSlam / kMapping: the scan or the robot reached beyond the largest grid allowed
  // (max_map_size_m, or the fixed grid): what lies beyond was not mapped.
  bool map_limit_reached = false;
  // kLocalization (a fixed known map): the estimate is off the map, and how many of the scan's
  // hit rays end off the map, of rays_checked hit rays.
  bool pose_off_map = false;
  int rays_off_map = 0;
  int rays_checked = 0;
};

class SlamSystem {
 public:
  // `options` must be valid; throws std::invalid_argument with validate()'s message otherwise.
  // All randomness is seeded from `seed`.
  SlamSystem(const SlamSystemOptions& options, uint64_t seed);
  ~SlamSystem();

  const SlamSystemOptions& options() const { return options_; }

  // kLocalization's map. Returns false with *error when the map is unusable (empty, no free
  // cell); the system keeps its previous map. Initializes the particles (initial_pose or
  // global_localization).
  bool setKnownMap(const common::OccupancyMap& map, std::string* error);
  bool hasMap() const;

  // One scan with the odometry pose at its reference time. Rays with no finite geometry must
  // already be filtered (prepareScan does). A non-finite odometry pose skips the scan.
  SlamUpdate update(const geometry::Pose2D& odom, const common::LaserRays& rays);

  // rviz "2D Pose Estimate": a new Gaussian cloud (kSlam / kLocalization); in kMapping the pose
  // jumps there. The odometry reference is kept, so the next scan moves the cloud by the motion
  // since the last one.
  // With relocalize_scans > 0 (kSlam / kLocalization), the next that many scans are weighed
  // against the map even while the robot stands still, and not mapped (see rebaseOdometry).
  void setPose(const geometry::Pose2D& pose_in_map, double std_xy_m, double std_theta_rad,
               int relocalize_scans = 0);
  // Spreads the particles over the free space of the map (known map, or the map built so far).
  bool initializeGlobal();
  // Forgets the map being built (kSlam / kMapping) and restarts at initial_pose.
  void reset();

  // The state a restarted node resumes from (see slam_state.h); the grid only in kSlam /
  // kMapping. stamp_s and run_id are left for the caller.
  SlamSnapshot snapshot() const;
  // Resumes from a snapshot: in kSlam / kMapping its grid becomes the map (its resolution and
  // log odds limits must equal the configured grid's; its size and origin too when the grid
  // does not grow, else it must fit max_map_size_m: a grown map is restored as it was); in every
  // mode the next scan places the robot at map_to_odom (+) its odometry, in a cloud of std_xy_m /
  // std_theta_rad (the odometry frame is the one the snapshot's map_to_odom was computed against: a
  // respawned SLAM node beside a running odometry), and the next relocalize_scans scans only
  // localize (see rebaseOdometry). False with *error, nothing changed, when the snapshot does not
  // fit (another mode, grid geometry or bad cells).
  bool restore(const SlamSnapshot& snapshot, double std_xy_m, double std_theta_rad,
               std::string* error, int relocalize_scans = 0);
  // The odometry jumped or went silent (a restarted odometry node, its frame back at 0): the
  // next scan's odometry becomes the reference without moving the estimate, so map -> odom
  // absorbs the jump instead of the pose. The robot may have moved while the odometry was
  // silent: the cloud is spread by std_xy_m / std_theta_rad (kSlam / kLocalization), on the
  // map's free space where it has some, and the next relocalize_scans scans are weighed against
  // the map even when the robot stands still, and not mapped, so the map is not drawn from a
  // pose being corrected. Relocalizing (here, after restore or setPose) roughens the cloud
  // before each of those scans without pushing particles off the free space.
  void rebaseOdometry(double std_xy_m = 0.0, double std_theta_rad = 0.0, int relocalize_scans = 0);
  // The same, when the odometry may have gone on measuring across the break (a silence whose
  // step is one the robot can make: the odometry node ran on while its driver respawned, or it
  // only stalled). Only the odometry knows which it was, so the cloud holds both hypotheses:
  // followed_share of it follows the odometry's step from the last scan (spread by
  // followed_std_xy_m / followed_std_theta_rad), the rest stays around the estimate as above. The
  // scans then decide; relocalizing roughens by the followed spread, so the followed part is not
  // blurred into the wide one. kMapping keeps the estimate, as above.
  void rebaseOdometry(double std_xy_m, double std_theta_rad, int relocalize_scans,
                      double followed_share, double followed_std_xy_m,
                      double followed_std_theta_rad);

  // Changes the tunable parts live (dynamic_reconfigure): action and sensor models, filter,
  // mapper log odds, particle count. The mode, the grid geometry and the initial pose are
  // start-up only (they are ignored here). Returns false with *error for invalid options.
  bool setTunableOptions(const SlamSystemOptions& options, std::string* error);

  geometry::Pose2D pose() const { return pose_; }
  // map -> odom from the latest estimate and the odometry of the same scan (identity before the
  // first scan, or initial_pose in kMapping).
  geometry::Pose2D mapToOdom() const { return map_to_odom_; }
  const ParticleVector& particles() const;
  int scansProcessed() const { return scans_; }

  // The current map: the known map (kLocalization) or the grid built so far.
  common::OccupancyMap map() const;
  const common::LogOddsGrid* grid() const { return grid_.get(); }
  // Bumped every time the map changes (for throttled publishing).
  uint64_t mapVersion() const { return map_version_; }

 private:
  void rebuildSensorModel();
  // kSlam / kMapping: grows the grid for a scan to be mapped at pose_ (see max_map_size_m).
  void growForScan(const common::LaserRays& rays, SlamUpdate* out);
  // kLocalization: fills out's off-map fields from the estimate and the scan.
  void checkOnKnownMap(const common::LaserRays& rays, SlamUpdate* out) const;
  const LikelihoodField& sensorModel() const;
  void refreshSensorMap();
  void startRelocalizing(int scans, double std_xy_m, double std_theta_rad);
  // Roughens the cloud for one relocalizing scan; false when no relocalization is under way.
  bool relocalizeStep();

  SlamSystemOptions options_;
  uint64_t seed_;
  std::unique_ptr<ParticleFilter> filter_;
  std::unique_ptr<slam::Mapper> mapper_;
  std::unique_ptr<common::LogOddsGrid> grid_;
  std::unique_ptr<SimplifiedLikelihoodField> simplified_;
  std::unique_ptr<GaussianLikelihoodField> gaussian_;
  common::OccupancyMap known_map_;
  double known_map_cos_ = 1.0, known_map_sin_ = 0.0;  // of known_map_'s origin yaw
  bool have_known_map_ = false;
  bool sensor_map_stale_ = true;
  // The next refresh rebuilds the whole table (the grid was replaced, not just updated).
  bool sensor_full_rebuild_ = true;
  geometry::Pose2D pose_;
  geometry::Pose2D map_to_odom_;
  bool have_last_mapped_ = false;
  geometry::Pose2D last_mapped_pose_;
  bool have_first_odom_ = false;
  geometry::Pose2D first_odom_;      // kMapping: odometry at the first scan (or last setPose)
  geometry::Pose2D mapping_origin_;  // kMapping: map pose of the robot at first_odom_
  bool have_last_odom_ = false;
  geometry::Pose2D last_odom_;  // odometry of the last scan
  bool restored_map_ = false;   // the grid came from a snapshot
  // A new cloud and a relocalization, armed by restore() or rebaseOdometry() for the next scan
  // (whose odometry becomes the motion reference).
  struct Reanchor {
    enum class Kind { kNone, kRestore, kRebase };
    Kind kind = Kind::kNone;  // kRestore: the cloud goes to map_to_odom_ (+) that odometry
    double std_xy_m = 0.0;
    double std_theta_rad = 0.0;
    int relocalize_scans = 0;
    double followed_share = 0.0;  // kRebase: the part of the cloud that follows the odometry
    double followed_std_xy_m = 0.0;
    double followed_std_theta_rad = 0.0;
  };
  Reanchor reanchor_;
  // The point is on the free space of the map (known map: a known free cell; grid: an observed
  // cell of negative log odds); true without a map.
  bool onFreeSpace(double x_m, double y_m) const;
  // The known map's cell holding a world point; false off the map.
  bool knownMapCell(double x_m, double y_m, int* col, int* row) const;
  // A rebase's cloud (rebaseOdometry): followed_share of it around `followed`, the rest around
  // the estimate on the free space.
  void spreadRebasedCloud(const geometry::Pose2D& followed, double followed_share,
                          const Reanchor& r);
  // The relocalization under way: scans left of `total`, roughening spread at its start.
  struct Relocalization {
    int left = 0;
    int total = 0;
    double std_xy_m = 0.0;
    double std_theta_rad = 0.0;
  };
  Relocalization relocalization_;
  int scans_ = 0;
  uint64_t map_version_ = 0;
};

}  // namespace mbot::slam
