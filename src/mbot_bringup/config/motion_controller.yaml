# motion_controller (mbot_navigation): the seed's "smart" polar controller (II-A-2, Table V).
# Gains that violate the strong stability condition (seed Eq. 5) stop the node at start-up.
global_frame: map
robot_frame: base_link
control_rate_hz: 20.0
pose_timeout_s: 0.5     # stop when tf map -> base_link is older than this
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
turn_in_place_exit_rad: 0.17
