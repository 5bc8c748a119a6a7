name: paper-corridor
description: "Paper Fig. 4: 12 robots pass a barrier through a corridor 3 m clear and 10 m long to reach (29, 0)."
version: 1
world:
  dt: 0.03
  duration: 120
  seed: 0
robot:
  radius: 0.25
  max_speed: 2.0
  vision_radius: 4.0
  rays: 32
groups:
  - name: swarm
    count: 12
    target: [29, 0]
    goal_radius: 2.0
    start:
      grid: {center: [0, 0], spacing: 2.0, columns: 4}
obstacles:
  - wall: {points: [[10.1, 20], [10.1, 1.6], [20, 1.6]], thickness: 0.2}
  - wall: {points: [[10.1, -20], [10.1, -1.6], [20, -1.6]], thickness: 0.2}
