# explore.launch params_file:=$(find mbot_bringup)/config/explore_large.yaml: exploring a world
# larger than a few rooms (the generated wing and campus worlds of mbot_sim). mbot_slam runs its
# pose-graph back end, so that a loop the robot closes on its way (or home) corrects the drift of
# the particle filter's map; test/explore_wing.test explores the wing with it. Measured in
# launch_docs/explore.md ("Larger worlds"): wing seeds 1-3 wall precision 0.891 mean against
# 0.878 without the back end, the same coverage (>= 99.7 %) and no collision.
mbot_slam:
  backend: graph
# explore.launch's 10 m mapping range holds here too: wing seeds 1-3 done in 162.9 / 170.3 /
# 156.5 s, wall precision 0.934 / 0.926 / 0.919, against 171.6 s and 0.870 with 5 m (seed 1).
# The nearest frontier first, not frontier_explorer.yaml's tour: in the wing (seed 1, with
# explore.launch's 10 m mapping range) the tour zigzagged between the two sides of a separating
# wall, done 286.0 s and 84.5 m of path against 162.9 s and 55.1 m nearest first.
frontier_explorer:
  frontier_order: nearest_centroid
