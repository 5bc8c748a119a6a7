name: open-field
description: "Smoke test: 9 robots in a 3x3 grid drive 20 m to (20, 0) with no obstacles."
version: 1
world:
  dt: 0.03
  duration: 60
  seed: 0
groups:
  - name: swarm
    count: 9
    target: [20, 0]
    goal_radius: 2.0
    start:
      grid: {center: [0, 0], spacing: 2.0, columns: 3}
obstacles: []
