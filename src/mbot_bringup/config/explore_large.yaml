# explore.launch params_file:=$(find mbot_bringup)/config/explore_large.yaml: exploring a world
# larger than a few rooms (the generated wing and campus worlds of mbot_sim). mbot_slam runs its
# pose-graph back end, so that a loop the robot closes on its way (or home) corrects the drift of
# the particle filter's map; test/explore_wing.test explores the wing with it. Measured in
# launch_docs/explore.md ("Larger worlds"): wing seeds 1-3 wall precision 0.891 mean against
# 0.878 without the back end, the same coverage (>= 99.7 %) and no collision.
mbot_slam:
  backend: graph
