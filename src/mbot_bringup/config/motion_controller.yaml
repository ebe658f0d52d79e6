# motion_controller (mbot_navigation): follows /plan. Two laws (mbot_core navigation/motion_controller.h):
#   pursuit  pure pursuit of a point lookahead_m ahead on the path; stops and turns in place at
#            sharp corners; the goal's last centimetres and the final heading with the polar law.
#   polar    the seed's "smart" polar controller (II-A-2, Table V) from waypoint to waypoint.
# Gains that violate the strong stability condition (seed Eq. 5) stop the node at start-up, in
# either mode (pursuit uses them at the goal and for turning in place).
controller: pursuit
global_frame: map
robot_frame: base_link
control_rate_hz: 20.0
pose_timeout_s: 0.3     # stop when tf map -> base_link is older than this (odometry tf comes at 100 Hz)
stop_hold_s: 0.5        # after a stop, send zeros this long, then go quiet (teleop can drive)
use_goal_heading: true  # turn to the goal's orientation at the end (rviz "2D Nav Goal" arrow)
k_rho: 3.0              # seed Table V "Smart": k_d
k_alpha: 50.0
k_beta: -10.0
max_gain_dt: 0.5        # gains scaled down together when k_alpha * dt > this (keeps Eq. 5)
max_linear_speed_m_s: 0.25
max_angular_speed_rad_s: 2.0
max_linear_accel_m_s2: 0.5
max_angular_accel_rad_s2: 4.0
waypoint_tolerance_m: 0.10
goal_position_tolerance_m: 0.01
goal_heading_tolerance_rad: 0.03
turn_in_place_enter_rad: 0.87
turn_in_place_exit_rad: 0.17   # polar only; pursuit aligns to align_tolerance_rad
# Pursuit only. Lateral errors decay as exp(-s / lookahead_m) per metre driven (damping 0.71).
# Tuned offline with mbot_core's drive_sim (simulator + firmware in the loop, pose error redrawn
# at 8 Hz): L 0.3 / 0.25 / 0.2 / 0.15 m gave lateral RMS 2.9 / 2.2 / 1.7 / 1.2 mm with the
# integral; 0.2 m keeps a margin for the real pose's latency.
lookahead_m: 0.2
lateral_integral_gain: 30.0   # 1/m^3; removes the offset of a curvature bias (< 4 / lookahead_m^3)
max_integral_curvature: 0.5   # rad/m
corner_tolerance_m: 0.01  # a sharp corner is reached this close to it (then: turn in place)
align_tolerance_rad: 0.05  # turning in place ends when heading this close to the look-ahead point
# Pursuit: stop and turn in place at corners sharper than this, round the rest within the
# lookahead (curvature-limited speed). 1.75 rad (100 deg) rounds the planner's right angles:
# maze exploration (explore_benchmark.py, seeds 1-3) 59.1 -> 49.6 s to done, 0 collisions.
corner_stop_rad: 1.75
tf_max_future_s: 1.0    # tf stamped further ahead of now is dropped (tf_guard.h); < tf2's 10 s cache
# Localization health (mbot_core/navigation/localization_health.h): stop with status
# localization_lost while the map pose is not to be trusted. The same keys are in
# astar_planner.yaml; keep them equal except recovery_hold_s.
localization:
  # Jump check: lost when the tf pose moves more than max_speed * dt + margin between two
  # updates. The maxima are the MBot Classic's own, not the controller's: full duty is
  # (1 - 0.084) / 0.0058 RPM = 16.5 rad/s at the wheel = 0.69 m/s, and 2 x 0.69 / 0.156 m =
  # 8.9 rad/s turning on the spot (seed Table I motor, mbot_odometry.yaml geometry).
  max_speed_m_s: 0.8
  max_angular_speed_rad_s: 9.0
  # The margins absorb SLAM's map -> odom corrections, which come at once with each scan (8 Hz).
  # Measured on three maze explorations (headless, seeds 1-3, ~3000 tf poses each at 20 Hz, 0
  # localization_lost): no update moved further than 0.8 m/s * dt at all, and the particle
  # cloud's std was <= 5.7 mm (median 2.5 mm) in x/y and <= 8.9 mrad (median 3.5 mrad) in yaw,
  # so corrections are a few mm. The margins are what is safe, not what is normal: a jump up
  # to min_clearance_m (0.15 m) stays inside the clearance band around the planned path, and
  # 0.3 rad moves a waypoint 0.5 m ahead by 0.15 m sideways (26x / 34x the largest std seen).
  jump_margin_m: 0.15
  jump_margin_rad: 0.3
  # Particle spread (/slam/pose covariance [0], [7], [35]) beyond these: lost. 0.15 m / 0.25 rad
  # are 26x / 28x the largest measured in normal operation; rviz's "2D Pose Estimate" (std 0.5 m,
  # 0.26 rad) is above them, so after one the robot waits until SLAM's cloud has converged
  # (the filter updates only while the robot moves: nudge it with teleop if it stands still).
  max_std_xy_m: 0.15
  max_std_yaw_rad: 0.25
  map_margin_m: 0.5       # the pose may lie this far outside /map's rectangle
  # Healthy again only after this long without a bad input. Longer than astar_planner's 0.5 s,
  # so after a relocalisation its replan from the new pose arrives before this drives again.
  recovery_hold_s: 1.0
