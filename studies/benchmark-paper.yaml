# The sweep benchmark of issue 6: the paper's 3 scenarios x 100 seeds = 300 runs.
#   swarmnav sweep studies/benchmark-paper.yaml --out runs/bench --workers 2
name: benchmark-paper
description: The paper's three scenarios, 100 jittered seeds each, full controller.
scenarios: [../scenarios/paper-*.yaml]
seeds: 100
overrides:
  groups.*.start.jitter: 0.3
