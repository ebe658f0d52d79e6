#include "mbot_core/slam/slam_system.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mbot_core/common/random.h"
#include "mbot_core/geometry/angles.h"

namespace mbot::slam {
namespace {

double nonNegative(double v) { return std::isfinite(v) ? std::max(0.0, v) : 0.0; }

bool finitePose(const geometry::Pose2D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

}  // namespace

bool parseSlamMode(const std::string& name, SlamMode* mode) {
  if (name == "slam") {
    *mode = SlamMode::kSlam;
  } else if (name == "localization") {
    *mode = SlamMode::kLocalization;
  } else if (name == "mapping") {
    *mode = SlamMode::kMapping;
  } else {
    return false;
  }
  return true;
}

std::string slamModeName(SlamMode mode) {
  switch (mode) {
    case SlamMode::kSlam:
      return "slam";
    case SlamMode::kLocalization:
      return "localization";
    case SlamMode::kMapping:
      return "mapping";
  }
  return "?";
}

bool parseSensorModelType(const std::string& name, SensorModelType* type) {
  if (name == "simplified") {
    *type = SensorModelType::kSimplified;
  } else if (name == "gaussian") {
    *type = SensorModelType::kGaussian;
  } else {
    return false;
  }
  return true;
}

std::string sensorModelTypeName(SensorModelType type) {
  return type == SensorModelType::kSimplified ? "simplified" : "gaussian";
}

std::string SlamSystemOptions::validate(const std::string& prefix) const {
  std::string e = grid.validate(prefix);
  if (e.empty()) e = mapper.validate(prefix);
  if (e.empty()) e = filter.validate(prefix);
  if (e.empty()) e = simplified.validate(prefix);
  if (e.empty()) e = gaussian.validate(prefix);
  if (!e.empty()) return e;
  if (!finitePose(initial_pose)) return prefix + "initial_pose must be finite";
  if (!(initial_std_xy_m >= 0.0 && initial_std_xy_m < 1e3)) {
    return prefix + "initial_std_xy_m must be in [0, 1000)";
  }
  if (!(initial_std_theta_rad >= 0.0 && initial_std_theta_rad <= 10.0)) {
    return prefix + "initial_std_theta_rad must be in [0, 10]";
  }
  if (!(max_map_size_m == 0.0 ||
        (std::isfinite(max_map_size_m) && max_map_size_m <= 1e5 &&
         max_map_size_m + 1e-9 >= grid.width_cells * grid.resolution_m &&
         max_map_size_m + 1e-9 >= grid.height_cells * grid.resolution_m))) {
    return prefix + "max_map_size_m must be 0 (fixed grid) or at least the grid's width and height";
  }
  if (max_map_size_m > 0.0) {
    const double cells = std::ceil(max_map_size_m / grid.resolution_m);
    if (cells * cells > static_cast<double>(int64_t{1} << 28)) {
      return prefix + "max_map_size_m / resolution must be at most 16384 cells";
    }
  }
  if (!(std::isfinite(map_grow_margin_m) && map_grow_margin_m >= 0.0 && map_grow_margin_m <= 1e4)) {
    return prefix + "map_grow_margin_m must be in [0, 10000]";
  }
  if (!(map_update_min_dist_m >= 0.0 && map_update_min_dist_m < 1e3)) {
    return prefix + "map_update_min_dist_m must be in [0, 1000)";
  }
  if (!(map_update_min_angle_rad >= 0.0 && map_update_min_angle_rad <= 10.0)) {
    return prefix + "map_update_min_angle_rad must be in [0, 10]";
  }
  return "";
}

SlamSystem::SlamSystem(const SlamSystemOptions& options, uint64_t seed)
    : options_(options), seed_(seed) {
  const std::string error = options.validate();
  if (!error.empty()) throw std::invalid_argument(error);
  filter_ = std::make_unique<ParticleFilter>(options_.filter, seed_);
  mapper_ = std::make_unique<slam::Mapper>(options_.mapper);
  if (options_.mode != SlamMode::kLocalization) {
    grid_ = std::make_unique<common::LogOddsGrid>(options_.grid);
  }
  rebuildSensorModel();
  reset();
}

SlamSystem::~SlamSystem() = default;

void SlamSystem::rebuildSensorModel() {
  simplified_ = std::make_unique<SimplifiedLikelihoodField>(options_.simplified);
  gaussian_ = std::make_unique<GaussianLikelihoodField>(options_.gaussian);
  sensor_map_stale_ = true;
  sensor_full_rebuild_ = true;
  refreshSensorMap();
}

const LikelihoodField& SlamSystem::sensorModel() const {
  if (options_.sensor_model == SensorModelType::kSimplified) return *simplified_;
  return *gaussian_;
}

void SlamSystem::refreshSensorMap() {
  if (!sensor_map_stale_) return;
  if (have_known_map_) {
    if (options_.sensor_model == SensorModelType::kSimplified) {
      simplified_->setMap(known_map_);
    } else {
      gaussian_->setMap(known_map_);
    }
  } else if (grid_ && scans_ > 0) {
    // Only the region the scans changed since the last refresh (the same table as a full
    // rebuild; a grown grid is rebuilt whole).
    const common::CellBox changed = grid_->changedCells();
    if (options_.sensor_model == SensorModelType::kSimplified) {
      if (sensor_full_rebuild_) {
        simplified_->setMap(*grid_);
      } else {
        simplified_->updateMap(*grid_, changed);
      }
    } else {
      if (sensor_full_rebuild_) {
        gaussian_->setMap(*grid_);
      } else {
        gaussian_->updateMap(*grid_, changed);
      }
    }
    grid_->clearChangedCells();
    sensor_full_rebuild_ = false;
  } else {
    return;  // nothing to score against yet
  }
  sensor_map_stale_ = false;
}

bool SlamSystem::setKnownMap(const common::OccupancyMap& map, std::string* error) {
  if (map.width <= 0 || map.height <= 0 ||
      map.cells.size() != static_cast<size_t>(map.width) * map.height ||
      !(map.resolution_m > 0.0)) {
    if (error) *error = "the map is empty or malformed";
    return false;
  }
  if (std::none_of(map.cells.begin(), map.cells.end(), [](int8_t v) { return v >= 0 && v < 50; })) {
    if (error) *error = "the map has no free cell to localize in";
    return false;
  }
  known_map_ = map;
  known_map_cos_ = std::cos(map.origin_yaw_rad);
  known_map_sin_ = std::sin(map.origin_yaw_rad);
  have_known_map_ = true;
  filter_->setFreeSpace(known_map_);
  sensor_map_stale_ = true;
  refreshSensorMap();
  ++map_version_;
  if (options_.global_localization) {
    initializeGlobal();
  } else {
    filter_->initializeAroundPose(options_.initial_pose, options_.initial_std_xy_m,
                                  options_.initial_std_xy_m, options_.initial_std_theta_rad);
    pose_ = options_.initial_pose;
  }
  return true;
}

bool SlamSystem::hasMap() const {
  return have_known_map_ || (grid_ && (scans_ > 0 || restored_map_));
}

void SlamSystem::reset() {
  if (grid_) grid_ = std::make_unique<common::LogOddsGrid>(options_.grid);
  scans_ = 0;
  have_last_mapped_ = false;
  have_first_odom_ = false;
  reanchor_ = Reanchor{};
  relocalization_ = Relocalization{};
  restored_map_ = false;
  sensor_full_rebuild_ = true;
  pose_ = options_.initial_pose;
  map_to_odom_ = options_.mode == SlamMode::kMapping ? options_.initial_pose : geometry::Pose2D{};
  filter_->actionModel().reset();
  filter_->initializeAroundPose(options_.initial_pose, options_.initial_std_xy_m,
                                options_.initial_std_xy_m, options_.initial_std_theta_rad);
  if (!have_known_map_) sensor_map_stale_ = true;
  ++map_version_;
}

void SlamSystem::setPose(const geometry::Pose2D& pose_in_map, double std_xy_m, double std_theta_rad,
                         int relocalize_scans) {
  if (!finitePose(pose_in_map)) return;
  if (options_.mode == SlamMode::kMapping) {
    // From now on the pose is pose_in_map composed with the odometry since the last scan.
    mapping_origin_ = pose_in_map;
    if (have_first_odom_) first_odom_ = last_odom_;
    pose_ = pose_in_map;
    if (have_first_odom_) map_to_odom_ = geometry::compose(pose_, geometry::inverse(last_odom_));
    return;
  }
  filter_->initializeAroundPose(pose_in_map, std_xy_m, std_xy_m, std_theta_rad);
  pose_ = pose_in_map;
  startRelocalizing(relocalize_scans, std_xy_m, std_theta_rad);
}

void SlamSystem::startRelocalizing(int scans, double std_xy_m, double std_theta_rad) {
  relocalization_.left = relocalization_.total = std::max(0, scans);
  relocalization_.std_xy_m = nonNegative(std_xy_m);
  relocalization_.std_theta_rad = nonNegative(std_theta_rad);
}

bool SlamSystem::relocalizeStep() {
  // Relocalizing: weigh every scan against the map, moving or not (the action model's gates
  // would wait for motion; a robot stopped for a bad pose would wait forever). The cloud is
  // roughened before each of these updates, by a spread that shrinks from the one the
  // relocalization started with to a floor: resampling without motion noise would otherwise
  // collapse it onto the best of its first samples.
  Relocalization& r = relocalization_;
  if (r.left <= 0 || options_.mode == SlamMode::kMapping) return false;
  const double share = static_cast<double>(r.left) / std::max(1, r.total);
  --r.left;
  if (!hasMap()) return true;
  constexpr double kFloorXyM = 0.005, kFloorThetaRad = 0.005;
  const double sxy = std::max(kFloorXyM, r.std_xy_m * share);
  const double sth = std::max(kFloorThetaRad, r.std_theta_rad * share);
  // Roughening does not push a particle off the free space (see spreadRebasedCloud): a moved
  // sample off it is drawn again a few times, then the particle stays where it was.
  constexpr int kFreeSpaceTries = 5;
  ParticleVector particles = filter_->particles();
  std::mt19937_64& rng = filter_->rng();
  for (Particle& p : particles) {
    const bool was_free = onFreeSpace(p.pose.x, p.pose.y);
    for (int attempt = 0; attempt < kFreeSpaceTries; ++attempt) {
      const double x = p.pose.x + sxy * common::gaussian(rng);
      const double y = p.pose.y + sxy * common::gaussian(rng);
      if (!was_free || onFreeSpace(x, y)) {
        p.pose.x = x;
        p.pose.y = y;
        break;
      }
    }
    p.pose.theta = geometry::wrapAngle(p.pose.theta + sth * common::gaussian(rng));
  }
  filter_->setParticles(particles);  // also re-arms the forced (motion-free) update
  return true;
}

SlamSnapshot SlamSystem::snapshot() const {
  SlamSnapshot s;
  s.mode = slamModeName(options_.mode);
  s.pose = pose_;
  s.map_to_odom = map_to_odom_;
  if (grid_ && !have_known_map_) {
    s.has_grid = true;
    s.grid = grid_->options();
    s.log_odds = grid_->logOdds();
    s.observed = grid_->observedMask();
  }
  return s;
}

bool SlamSystem::restore(const SlamSnapshot& s, double std_xy_m, double std_theta_rad,
                         std::string* error, int relocalize_scans) {
  auto fail = [error](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (s.mode != slamModeName(options_.mode)) {
    return fail("the state is from mode " + s.mode + ", this is " + slamModeName(options_.mode));
  }
  if (!finitePose(s.map_to_odom) || !std::isfinite(std_xy_m) || !std::isfinite(std_theta_rad) ||
      std_xy_m < 0.0 || std_theta_rad < 0.0) {
    return fail("non-finite map -> odom or spread");
  }
  const bool wants_grid = grid_ && !have_known_map_;
  if (wants_grid != s.has_grid) return fail("the state has no map being built");
  if (wants_grid) {
    const common::LogOddsGridOptions& a = options_.grid;
    const common::LogOddsGridOptions& b = s.grid;
    const bool grows = options_.max_map_size_m > 0.0;
    const double max_m = options_.max_map_size_m + 1e-9;
    const bool same_cells = a.resolution_m == b.resolution_m && a.min_log_odds == b.min_log_odds &&
                            a.max_log_odds == b.max_log_odds;
    const bool same_extent = a.width_cells == b.width_cells && a.height_cells == b.height_cells &&
                             a.origin_x_m == b.origin_x_m && a.origin_y_m == b.origin_y_m;
    const bool fits = grows && b.width_cells * b.resolution_m <= max_m &&
                      b.height_cells * b.resolution_m <= max_m;
    if (!same_cells || !(same_extent || fits)) {
      return fail("the saved grid (" + std::to_string(b.width_cells) + " x " +
                  std::to_string(b.height_cells) + " cells at " + std::to_string(b.resolution_m) +
                  " m) is not the configured one (" + std::to_string(a.width_cells) + " x " +
                  std::to_string(a.height_cells) + " at " + std::to_string(a.resolution_m) +
                  " m, max_map_size_m " + std::to_string(options_.max_map_size_m) + ")");
    }
    common::LogOddsGridOptions geometry = options_.grid;  // a grown map keeps its extent
    geometry.width_cells = b.width_cells;
    geometry.height_cells = b.height_cells;
    geometry.origin_x_m = b.origin_x_m;
    geometry.origin_y_m = b.origin_y_m;
    if (!geometry.validate().empty()) return fail("the saved grid: " + geometry.validate());
    auto grid = std::make_unique<common::LogOddsGrid>(geometry);
    std::string why;
    if (!grid->assign(s.log_odds, s.observed, &why)) return fail(why);
    grid_ = std::move(grid);
    restored_map_ = true;
    have_last_mapped_ = false;
    sensor_map_stale_ = true;
    sensor_full_rebuild_ = true;
    ++map_version_;
  }
  map_to_odom_ = s.map_to_odom;
  pose_ = s.pose;
  reanchor_ = {Reanchor::Kind::kRestore, std_xy_m, std_theta_rad, std::max(0, relocalize_scans)};
  return true;
}

void SlamSystem::rebaseOdometry(double std_xy_m, double std_theta_rad, int relocalize_scans) {
  rebaseOdometry(std_xy_m, std_theta_rad, relocalize_scans, 0.0, 0.0, 0.0);
}

void SlamSystem::rebaseOdometry(double std_xy_m, double std_theta_rad, int relocalize_scans,
                                double followed_share, double followed_std_xy_m,
                                double followed_std_theta_rad) {
  // A restore still pending already takes the next odometry as its reference: keep it.
  const bool first = reanchor_.kind == Reanchor::Kind::kNone;
  if (first) reanchor_.kind = Reanchor::Kind::kRebase;
  reanchor_.std_xy_m = std::max(reanchor_.std_xy_m, nonNegative(std_xy_m));
  reanchor_.std_theta_rad = std::max(reanchor_.std_theta_rad, nonNegative(std_theta_rad));
  reanchor_.relocalize_scans = std::max(reanchor_.relocalize_scans, std::max(0, relocalize_scans));
  // Two breaks before one scan: the odometry's step spans both, so it is followed only if each
  // break allowed it.
  const double share = std::isfinite(followed_share) ? std::clamp(followed_share, 0.0, 1.0) : 0.0;
  reanchor_.followed_share = first ? share : std::min(reanchor_.followed_share, share);
  reanchor_.followed_std_xy_m = nonNegative(followed_std_xy_m);
  reanchor_.followed_std_theta_rad = nonNegative(followed_std_theta_rad);
}

bool SlamSystem::knownMapCell(double x_m, double y_m, int* col, int* row) const {
  const common::OccupancyMap& m = known_map_;
  const double dx = x_m - m.origin_x_m, dy = y_m - m.origin_y_m;
  const double u = (known_map_cos_ * dx + known_map_sin_ * dy) / m.resolution_m;
  const double v = (-known_map_sin_ * dx + known_map_cos_ * dy) / m.resolution_m;
  if (!(u >= 0.0 && v >= 0.0 && u < m.width && v < m.height)) return false;
  *col = static_cast<int>(u);
  *row = static_cast<int>(v);
  return true;
}

bool SlamSystem::onFreeSpace(double x_m, double y_m) const {
  if (have_known_map_) {
    int col = 0, row = 0;
    if (!knownMapCell(x_m, y_m, &col, &row)) return false;
    const int8_t cell = known_map_.at(col, row);
    return cell >= 0 && cell < 50;
  }
  if (!grid_) return true;
  int col = 0, row = 0;
  return grid_->worldToCell(x_m, y_m, &col, &row) && grid_->observed(col, row) &&
         grid_->at(col, row) < 0.0f;
}

void SlamSystem::spreadRebasedCloud(const geometry::Pose2D& followed, double followed_share,
                                    const Reanchor& r) {
  // Around the estimate, on the free space of the map: a sample beyond a wall or in unknown
  // space can score better than the truth (the likelihood fields only reward endpoints on
  // walls), and a wide spread draws many. A sample is drawn again a few times before it is
  // kept off the free space (a map with little free space yet).
  constexpr int kFreeSpaceTries = 20;
  ParticleVector particles = filter_->particles();
  std::mt19937_64& rng = filter_->rng();
  const size_t n_followed = static_cast<size_t>(std::lround(followed_share * particles.size()));
  const double w = 1.0 / static_cast<double>(particles.size());
  for (size_t i = 0; i < particles.size(); ++i) {
    Particle& p = particles[i];
    const bool follows = i < n_followed;
    const geometry::Pose2D& mean = follows ? followed : pose_;
    const double sxy = follows ? r.followed_std_xy_m : r.std_xy_m;
    const double sth = follows ? r.followed_std_theta_rad : r.std_theta_rad;
    for (int attempt = 0; attempt < kFreeSpaceTries; ++attempt) {
      p.pose.x = mean.x + sxy * common::gaussian(rng);
      p.pose.y = mean.y + sxy * common::gaussian(rng);
      if (follows || onFreeSpace(p.pose.x, p.pose.y)) break;
    }
    p.pose.theta = geometry::wrapAngle(mean.theta + sth * common::gaussian(rng));
    p.weight = w;
  }
  filter_->setParticles(particles);
}

bool SlamSystem::initializeGlobal() {
  if (options_.mode == SlamMode::kMapping) return false;
  if (!have_known_map_) {
    if (!grid_ || scans_ == 0 || filter_->setFreeSpace(*grid_) == 0) return false;
  }
  return filter_->initializeUniform();
}

bool SlamSystem::setTunableOptions(const SlamSystemOptions& options, std::string* error) {
  SlamSystemOptions next = options_;
  next.mapper = options.mapper;
  next.filter = options.filter;
  next.sensor_model = options.sensor_model;
  next.simplified = options.simplified;
  next.gaussian = options.gaussian;
  next.map_update_min_dist_m = options.map_update_min_dist_m;
  next.map_update_min_angle_rad = options.map_update_min_angle_rad;
  next.global_localization = options.global_localization;
  next.initial_std_xy_m = options.initial_std_xy_m;
  next.initial_std_theta_rad = options.initial_std_theta_rad;
  const std::string e = next.validate();
  if (!e.empty()) {
    if (error) *error = e;
    return false;
  }
  options_ = next;
  filter_->setOptions(options_.filter);  // keeps the particles and the odometry reference
  if (filter_->numParticles() != options_.filter.num_particles) {
    filter_->setNumParticles(options_.filter.num_particles);
  }
  mapper_ = std::make_unique<slam::Mapper>(options_.mapper);
  rebuildSensorModel();
  return true;
}

const ParticleVector& SlamSystem::particles() const { return filter_->particles(); }

common::OccupancyMap SlamSystem::map() const {
  if (have_known_map_) return known_map_;
  if (grid_) return grid_->toOccupancyMap();
  return common::OccupancyMap{};
}

SlamUpdate SlamSystem::update(const geometry::Pose2D& odom, const common::LaserRays& rays) {
  SlamUpdate out;
  out.pose = pose_;
  if (!finitePose(odom)) return out;

  if (reanchor_.kind != Reanchor::Kind::kNone) {
    const Reanchor r = reanchor_;
    reanchor_ = Reanchor{};
    // A restore: the robot is where the saved correction puts this odometry. A rebase: the
    // odometry frame moved under us, the estimate stays. Either way the motion starts here.
    const bool restore = r.kind == Reanchor::Kind::kRestore;
    if (restore) pose_ = geometry::compose(map_to_odom_, odom);
    filter_->actionModel().reset();
    const bool spread =
        options_.mode != SlamMode::kMapping && (r.std_xy_m > 0.0 || r.std_theta_rad > 0.0);
    const bool follow = !restore && spread && r.followed_share > 0.0 && have_last_odom_;
    if (restore) {
      filter_->initializeAroundPose(pose_, r.std_xy_m, r.std_xy_m, r.std_theta_rad);
    } else if (spread) {
      // The odometry's own account of the break, from the estimate at the last scan.
      const geometry::Pose2D followed =
          follow ? geometry::compose(pose_, geometry::between(last_odom_, odom)) : pose_;
      spreadRebasedCloud(followed, follow ? r.followed_share : 0.0, r);
    }
    first_odom_ = odom;
    mapping_origin_ = pose_;
    have_first_odom_ = true;
    if (follow) {
      startRelocalizing(r.relocalize_scans, r.followed_std_xy_m, r.followed_std_theta_rad);
    } else {
      startRelocalizing(r.relocalize_scans, r.std_xy_m, r.std_theta_rad);
    }
  }
  const bool relocalizing = relocalizeStep();

  if (options_.mode == SlamMode::kMapping) {
    if (!have_first_odom_) {
      first_odom_ = odom;
      mapping_origin_ = options_.initial_pose;
      have_first_odom_ = true;
    }
    pose_ = geometry::compose(mapping_origin_, geometry::between(first_odom_, odom));
  } else if (!hasMap()) {
    // kSlam, first scan: nothing to localize against. It is mapped at the initial pose and
    // becomes the odometry reference of the next MCL step.
    if (options_.mode == SlamMode::kLocalization) return out;  // no map yet: wait for one
    filter_->actionModel().updateOdometry(odom);
  } else {
    refreshSensorMap();
    out.filter = filter_->update(odom, rays, sensorModel());
    out.localized = out.filter.updated;
    pose_ = filter_->estimate();
    if (have_known_map_) checkOnKnownMap(rays, &out);
  }
  map_to_odom_ = geometry::compose(pose_, geometry::inverse(odom));
  last_odom_ = odom;
  have_last_odom_ = true;
  out.pose = pose_;

  if (grid_ && !relocalizing) {
    bool map_it = true;
    if (have_last_mapped_ && options_.mode == SlamMode::kSlam) {
      const geometry::Pose2D d = geometry::between(last_mapped_pose_, pose_);
      map_it = std::hypot(d.x, d.y) >= options_.map_update_min_dist_m ||
               std::abs(d.theta) >= options_.map_update_min_angle_rad;
    }
    if (map_it) {
      growForScan(rays, &out);
      out.mapping = mapper_->integrateRays(pose_, rays, grid_.get());
      out.mapped = true;
      last_mapped_pose_ = pose_;
      have_last_mapped_ = true;
      sensor_map_stale_ = true;
      ++map_version_;
    }
  }
  ++scans_;
  return out;
}

void SlamSystem::growForScan(const common::LaserRays& rays, SlamUpdate* out) {
  common::CellBox box = mapper_->rayCells(pose_, rays, *grid_);
  int col = 0, row = 0;
  grid_->worldToCell(pose_.x, pose_.y, &col, &row);
  box.add(col, row);
  if (box.empty() ||
      (grid_->inBounds(box.min_col, box.min_row) && grid_->inBounds(box.max_col, box.max_row))) {
    return;
  }
  if (options_.max_map_size_m <= 0.0) {  // a fixed grid: the scan reaches beyond it
    out->map_limit_reached = true;
    return;
  }
  const double res = grid_->resolutionM();
  common::GridGrowthOptions growth;
  growth.max_width_cells =
      std::max(grid_->width(), static_cast<int>(std::floor(options_.max_map_size_m / res + 1e-6)));
  growth.max_height_cells =
      std::max(grid_->height(), static_cast<int>(std::floor(options_.max_map_size_m / res + 1e-6)));
  growth.margin_cells = static_cast<int>(std::ceil(options_.map_grow_margin_m / res));
  const common::GridGrowth g = grid_->growToInclude(box, growth);
  out->map_limit_reached = g.limited;
  if (g.grew) {
    out->map_grew = true;
    sensor_map_stale_ = true;  // the field sees the new geometry and rebuilds whole
    ++map_version_;
  }
}

void SlamSystem::checkOnKnownMap(const common::LaserRays& rays, SlamUpdate* out) const {
  int col = 0, row = 0;
  auto onMap = [&](double x, double y) { return knownMapCell(x, y, &col, &row); };
  out->pose_off_map = !onMap(pose_.x, pose_.y);
  const double c = std::cos(pose_.theta), s = std::sin(pose_.theta);
  for (const common::LaserRay& ray : rays.rays) {
    if (!ray.hit) continue;
    ++out->rays_checked;
    if (!onMap(pose_.x + c * ray.end_x - s * ray.end_y, pose_.y + s * ray.end_x + c * ray.end_y)) {
      ++out->rays_off_map;
    }
  }
}

}  // namespace mbot::slam
