# The default world with robots twice as fast: 0.2 d/tick forward (slow 0.1,
# reverse 0.1) and a wheel track of one robot diameter, so a one-wheel turn is
# still 0.2 / 1.0 rad = 11.5 degrees a tick (the paper's ~12 degrees/step).
# At the default 0.1 d/tick a robot needs 200 ticks just to push the box the
# 20 d to the edge and about 1000 ticks on average to find it in the 40 d
# arena, so the paper's step counts (Table 2: 300-777 steps to finish) are out
# of reach; at this pace subsumption.net finishes 39 of 40 five-robot runs.
# Proposed to the lead as the default (see docs/results/README.md).
speeds: {fast: 0.2, slow: 0.1, reverse: -0.1}
robot: {axle: 1.0}
