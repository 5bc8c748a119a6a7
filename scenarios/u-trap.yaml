name: u-trap
description: "Trap: a deep U (10 m wide, 8 m deep) opening towards 16 robots, target straight behind it."
version: 1
world: {dt: 0.03, duration: 180, seed: 0}
groups:
  - name: swarm
    count: 16
    target: [32, 0]
    goal_radius: 2.0
    start:
      grid: {center: [0, 0], spacing: 2.0, columns: 4}
obstacles:
  - wall: {points: [[10, 5], [18, 5], [18, -5], [10, -5]], thickness: 0.4}
