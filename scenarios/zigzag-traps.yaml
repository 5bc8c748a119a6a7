name: zigzag-traps
description: "Trap: two staggered L-shaped pockets that each catch the straight line to the target; 9 robots."
version: 1
world: {dt: 0.03, duration: 180, seed: 0}
groups:
  - name: swarm
    count: 9
    target: [34, 0]
    goal_radius: 2.0
    start:
      grid: {center: [0, 0], spacing: 2.0, columns: 3}
obstacles:
  - wall: {points: [[8, -3], [12, -3], [12, 7], [8, 7]], thickness: 0.3}
  - wall: {points: [[24, 3], [20, 3], [20, -7], [24, -7]], thickness: 0.3}
