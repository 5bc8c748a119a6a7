name: funnel-corridor
description: "A funnel narrowing from 16 m to a 2.6 m wide, 8 m long corridor; 12 robots."
version: 1
world: {dt: 0.03, duration: 150, seed: 0}
groups:
  - name: swarm
    count: 12
    target: [36, 0]
    goal_radius: 2.0
    start:
      grid: {center: [0, 0], spacing: 2.0, columns: 4}
obstacles:
  - wall: {points: [[8, 8], [16, 1.3], [24, 1.3]], thickness: 0.3}
  - wall: {points: [[8, -8], [16, -1.3], [24, -1.3]], thickness: 0.3}
