name: wall-door
description: "Trap: a 40 m wall with one 3 m door 8 m off the straight line; 12 robots."
version: 1
world: {dt: 0.03, duration: 150, seed: 0}
groups:
  - name: swarm
    count: 12
    target: [30, 0]
    goal_radius: 2.0
    start:
      grid: {center: [0, 0], spacing: 2.0, columns: 4}
obstacles:
  - wall: {points: [[12, -20], [12, 6.5]], thickness: 0.4}
  - wall: {points: [[12, 9.5], [12, 20]], thickness: 0.4}
