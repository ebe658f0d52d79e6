# mbot_slam: occupancy-grid SLAM with Monte Carlo localization (seed report II-B). Flat keys (the
# same names as dynamic_reconfigure's, cfg/Slam.cfg); every key is checked at start-up, an unknown
# or out-of-range one stops the node with a message naming it. The offline runner
# (slam_offline --config) reads this same file.

# --- start-up only ------------------------------------------------------------------------------
mode: slam                  # slam | localization (needs map_file) | mapping (odometry poses)
map_file: ""                # localization: a map_server YAML
map_frame: map
odom_frame: odom
base_frame: base_link
seed: 1                     # particle filter random seed
publish_tf: true            # map -> odom (REP 105)
map_publish_period_s: 1.0   # /map (latched) at most this often
transform_tolerance_s: 0.1  # map -> odom is stamped this far in the future, as amcl does
scan_wait_s: 0.5            # how long a scan may wait for odometry tf to reach its last ray
# The map being built (slam, mapping): its INITIAL size and placement. It grows (whole cells,
# existing cells stay where they are; /map then changes size and origin) whenever a scan's rays
# or the robot reach beyond it, by what is needed plus max(map_grow_margin_m, a quarter of its
# size) on that side, up to max_map_size_m along each axis. A scan reaching beyond that is
# clipped with a throttled ERROR. 0 = a fixed grid (the same ERROR when a scan leaves it).
# Localization mode keeps the loaded map as it is: leaving it is a throttled ERROR.
grid_width_m: 20.0
grid_height_m: 20.0
grid_resolution_m: 0.05
grid_origin_x_m: -10.0      # world position of the grid's lower-left corner
grid_origin_y_m: -10.0
max_map_size_m: 200.0       # >= grid_width_m, grid_height_m; 200 m at 0.05 m: ~16 M cells, ~300 MB
map_grow_margin_m: 2.0
min_log_odds: -10.0         # cells are clamped to [min, max]
max_log_odds: 10.0
# Where the robot starts in the map frame (slam/mapping: the map's frame is placed by it).
initial_x_m: 0.0
initial_y_m: 0.0
initial_yaw_rad: 0.0
# Scans: rays beyond max_range_m are "no return" (they clear space but mark nothing).
max_range_m: 5.0
min_range_m: 0.15
# A ray with no return (+inf or >= range_max: RPLidar dropouts on dark or glancing surfaces)
# clears free space only this far (0 = not at all), as gmapping's maxUrange / Cartographer's
# missing_data_ray_length bound it; a return beyond max_range_m still clears to max_range_m.
no_return_clear_m: 0.0
deskew: true                # place each ray at the pose of its own time (odometry)
# Untrusted scans: each rule drops the scan with a logged reason (throttled) naming the field.
scan_max_future_s: 0.5      # header.stamp later than now + this: dropped (never waited for)
scan_max_age_s: 2.0         # header.stamp earlier than now - this (0, another clock): dropped
scan_max_sweep_s: 1.0       # (n - 1) * |time_increment| above this, or above 2 x scan_time: dropped
scan_max_rays: 8192         # more rays than this: dropped (an RPLidar A1 gives 360-1450)
scan_queue_size: 20         # scans waiting for odometry; beyond it the oldest is dropped
# Odometry faster than this between two scans is a discontinuity (a restarted odometry node):
# the estimate is kept and map -> odom absorbs the jump. The MBot Classic: ~0.8 m/s, ~9 rad/s.
odom_max_speed_m_s: 1.5
odom_max_rate_rad_s: 12.0
odom_max_gap_s: 0.2         # odometry tf silent longer than this (a restarted node): a discontinuity
                            #   (watched per tf sample: a stall of this node is not a silence)
odom_rebase_std_xy_m: 0.1   # after a discontinuity (the robot moved unmeasured): cloud spread,
odom_rebase_std_theta_rad: 0.1
odom_rebase_speed_m_s: 0.5  # ... at least half of what the robot can move and turn during the
odom_rebase_rate_rad_s: 3.0 #   silence (navigation drives at most 0.25 m/s and 2 rad/s); when the
                            #   odometry's step across it is within these speeds (it may have gone on
                            #   measuring: a respawned driver), half the cloud follows that step,
                            #   spread by odom_rebase_std_*; the rest is drawn on free space
relocalize_scans: 8         #   then this many scans localize only (no mapping), moving or not
# Restarts (roslaunch respawn): map, pose and map -> odom saved atomically every
# state_save_period_s (0 = never) to <state_dir>/<run_id>.state ("" = ~/.ros/mbot_slam); a
# node started again in the same roscore run resumes from a state at most resume_max_age_s old.
state_dir: ""
state_save_period_s: 5.0
resume_max_age_s: 60.0
resume_std_xy_m: 0.05       # the resumed cloud's spread (the robot moved while the node was down)
resume_std_theta_rad: 0.05
# Pose-graph back end (loop closure; the node only: slam_offline has --backend / --graph-set).
# none: the particle filter alone (the MBot's small worlds). graph: slam and mapping modes feed
# every mapped scan to mbot_core's PoseGraphBackend on a worker thread (graph/queue_size scans
# wait for it; beyond that the oldest is dropped with a throttled WARN); /map is then drawn from
# the optimised keyframes, /slam/pose and map -> odom carry its correction, /slam/graph shows the
# keyframes, edges and loop closures. Ignored (with a WARN) in localization mode.
backend: none
graph/queue_size: 200
# Any other option of the back end is a graph/ key too: the field names of PoseGraphBackendOptions
# (mbot_core/slam/pose_graph_backend.h documents each and its default; matcher.X is
# graph/matcher_X, optimizer.X is graph/X), range-checked here and the whole set validated by
# PoseGraphBackendOptions::validate at start-up. slam_offline --config reads them the same way.
# Only what the MBot's worlds need differs from those defaults:
# the local match replaces the front end's motion only when it scores this much better. On the
# MBot's worlds the particle filter is at millimetres and the 5 cm matcher would make it worse
# (maze bag 0.004 -> 0.032 m with 0; 0.05 leaves the three bags exactly as without the back end);
# building-scale logs with a jumpy front end (MIT-CSAIL) want 0 (mbot_slam_building.yaml).
graph/local_override_margin: 0.05

# --- live (rosrun rqt_reconfigure rqt_reconfigure, or dynamic_reconfigure's dynparam) -------------
global_localization: false  # localization: start uniformly over the map's free space
initial_std_xy_m: 0.0       # spread of the first particle cloud around the initial pose
initial_std_theta_rad: 0.0
num_particles: 1000
# Action model (seed Eq. 7-8, Table VI): variance k1 |rotation|, k2 |translation|.
k1: 0.005
k2: 0.001
min_dist_m: 0.00025         # gates: particles move only past these increments
min_theta_rad: 0.002
min_std_xy_m: 0.003         # noise floors per update (0 = the seed's model, whose cloud
min_std_theta_rad: 0.003    #   collapses sideways on straight drives)
# Particle filter.
resample_ess_ratio: 1.0     # resample when ESS < ratio * N (1 = every update, as the seed)
alpha_slow: 0.001           # augmented MCL (localization with a known map): random particles
alpha_fast: 0.1             #   when the short-term likelihood drops below the long-term one
max_random_fraction: 0.5    # at most this fraction of the particles is replaced per update
injection_candidates: 50    # each injected particle: the best of this many random poses for the scan
estimate_top_fraction: 0.5  # pose from the best half by weight: follows the main mode of a split cloud
# Lost-robot search (localization on a known map; start-up only). The fit of the estimate is the
# geometric mean per ray of exp(-d^2 / (2 fit_sigma_m^2)) (d: end point to the nearest wall, each
# ray floored at 0.05), in (0, 1]: about 0.97 for a correct pose in the simulator, 0.85 - 0.95 on
# a maze look-alike. Below lost_fit, every update scores global_search_candidates free poses
# with global_search_beams rays and refines the best global_search_hypotheses; those that fit like
# a correct pose (>= lost_fit) take all particles, else those that fit better than the estimate
# get global_search_particles of them.
lost_fit: 0.95              # 0 = never lost (no search)
fit_sigma_m: 0.05
global_search_candidates: 5000  # 0 = no search
global_search_beams: 40
global_search_hypotheses: 10
global_search_particles: 100
# Sensor model: simplified (seed Algorithm 2, log odds) | gaussian (likelihood field); each mode
# gets the more accurate one, measured (src/mbot_slam/README.md, "MCL speed" and "Sensor models"):
# building the map (slam, mapping), simplified: bags/*.bag RMSE maze 0.0039 / square 0.0145 /
# fast 0.0017 m against gaussian's 0.0049 / 0.0102 / 0.0031 (two of three);
# localization on a known map, gaussian: bags square 0.0091 / fast 0.0166 / maze 0.0144 m against
# 0.0232 / 0.0288 / 0.0212, and the Willow map 0.0268 against 0.0328 m (all of them).
sensor_model: simplified
localization_sensor_model: gaussian
zeta: 0.5                   # simplified: weight of a diagonal neighbour's log odds
temperature: 8.0            # simplified: log odds per nat of log-likelihood
sigma_hit_m: 0.1            # gaussian
z_hit: 0.9
z_rand: 0.1
max_dist_m: 1.0
laser_range_max_m: 12.0
ray_stride: 1               # score every n-th hit ray
max_beams: 0                # at most this many rays per scan (0 = all)
interpolate: true           # bilinear between cell centres (false: the cell's value, as the seed)
# Mapping (seed II-B-1): log odds added per ray.
l_occ: 3.5
l_free: -1.0
protect_log_odds: 6.0        # rays no longer clear cells above this (confirmed walls; 0 = off)
l_occ_range_m: 2.5          # a hit farther than this adds l_occ * 2.5 / range (0 = always l_occ): its end point
                            #   is range x heading error off, so far hits alone cannot protect a cell one
                            #   off the wall (explore.launch at 10 m: office wall precision 0.968-0.976 -> 0.998-1.000)
map_update_min_dist_m: 0.0  # slam: map a scan only after this much motion (0 = every scan)
map_update_min_angle_rad: 0.0
