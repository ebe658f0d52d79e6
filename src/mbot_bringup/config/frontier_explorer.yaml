# frontier_explorer (mbot_navigation): seed report II-C (Algorithm 4, nearest frontier first).
global_frame: map
robot_frame: base_link
planner_ns: astar_planner
controller_ns: motion_controller
update_rate_hz: 2.0
# Targets must be goals the planner accepts: keep these equal to astar_planner.yaml's.
min_clearance_m: 0.15
occupied_threshold: 50
max_free_value: 49           # nav_msgs cells 0..49 are free (the SLAM map publishes 0 / 100 / -1)
min_frontier_length_m: 0.3   # shorter frontiers are dropped: narrower than the 2 x 0.15 m gap the
                             #   planner needs, mostly slivers in furniture shadows. 0.15 -> 0.3:
                             #   office 360-361 -> 314-318 s to done (seed 1), coverage 1.000 on the
                             #   maze, office and wing (0.999); maze and wing times unchanged
start_search_radius_m: 0.3
# A run of at most this many unknown cells in a wall's line with a wall cell at both ends makes no
# frontier (0 = off): a wall seen at a glancing angle is hit every few cells, and what lies between
# the hits hides no space. 0 -> 5 (launch_docs/explore.md, seeds 1 / 2 / 3): office done 279 /
# 285 / 270 -> 271 / 227 / 266 s, wing (explore_large.yaml) 300 / 249 / 285 -> 241 / 266 / 273 s,
# maze 46.7 / 45.5 / 48.6 -> 46.8 / 46.6 / 48.4 s; 8 cells: office 302 / 330 / 293 s
wall_gap_cells: 5
target_radius_m: 0.5         # a target is a navigable cell within this of the frontier
blacklist_radius_m: 0.25
max_plan_attempts: 10
goal_timeout_s: 60.0
# ... plus this per metre of the goal's planned path: 8 s/m is 0.125 m/s, about half the robot's
# average; without it the 20 m drive home on the 24 x 21 m campus world ran out of the 60 s.
goal_timeout_per_m_s: 8.0
return_home: true
home_tolerance_m: 0.05
resume_on_new_frontier: true
# Re-targeting while driving (mbot_core navigation/exploration.h; 0 = off):
# goal_reached_radius_m 0.2 (drop a goal this close, no stop there): maze 94 -> 55 s to done but
# office seed 1 still exploring at 517 s (before: done at 386 s; it leaves frontiers behind and
# comes back): off.
goal_reached_radius_m: 0.0
goal_tolerance_m: 0.05       # a frontier goal is reached (blacklisted, as the controller's "goal
                             #   reached") this close: the controller's 1 cm is for users' goals
progress_timeout_s: 15.0     # a frontier goal is given up (blacklisted) when the robot has not moved
                             #   5 cm for this long: two of 26 maze missions stood 63 and 72 s
middle_first: true           # a frontier's middle is its first target, its nearest point second: the
                             #   nearest point, seen from there, often left the rest a frontier, and
                             #   the middle came next anyway (maze 3x2 runs 52-55 -> 51.2 s mean to
                             #   done, office 368-389 -> 360-361 s, wing 190-248 -> 170 s)
goal_frontier_seen_fraction: 1.0  # drop a goal once this fraction of its frontier's cells is seen
# nearest_centroid, shortest_path (the detector's path distance to the target) or tour: the first
# stop of the shortest open tour from the robot through the 12 nearest candidates (path distances
# over free cells), its later legs weighted by tour_later_weight (1 = the shortest tour, 0 =
# nearest by path). With explore.launch's 10 m mapping range: office 294-305 -> 266-293 s to
# done (seeds 1-3; nearest first measured on seeds 1, 2); maze unchanged (46.6 -> 47.3 s mean);
# the full tour (1.0) 248 s in the office but 67.8 s in the maze (it defers a near frontier and
# new ones appear meanwhile).
frontier_order: tour
tour_later_weight: 0.3
finish_confirm_s: 1.0             # "no frontier left" must hold this long before going home
plan_candidates: 1                # plan this many candidates, take the shortest plan
turn_cost_m_per_rad: 0.0          # + this per radian of turn towards a candidate (0 = off)
tf_max_future_s: 1.0         # tf stamped further ahead of now is dropped (tf_guard.h)
