name: cylinder-forest
description: "A forest of 24 cylinders (radius 0.5-1.2 m) between 20 robots and their target."
version: 1
world: {dt: 0.03, duration: 120, seed: 0}
groups:
  - name: swarm
    count: 20
    target: [40, 0]
    goal_radius: 2.5
    start:
      grid: {center: [0, 0], spacing: 2.0, columns: 5}
obstacles:
  - circle: {center: [10, -6], radius: 0.8}
  - circle: {center: [10, 0.5], radius: 1.0}
  - circle: {center: [10.5, 6], radius: 0.6}
  - circle: {center: [13.5, -3], radius: 1.2}
  - circle: {center: [13, 3.5], radius: 0.7}
  - circle: {center: [14, 9], radius: 0.9}
  - circle: {center: [14, -9], radius: 0.6}
  - circle: {center: [17, 0], radius: 0.9}
  - circle: {center: [17.5, -6.5], radius: 1.0}
  - circle: {center: [17, 6.5], radius: 1.1}
  - circle: {center: [20.5, -3], radius: 0.6}
  - circle: {center: [20, 3], radius: 1.0}
  - circle: {center: [21, 9], radius: 0.7}
  - circle: {center: [21, -9.5], radius: 0.8}
  - circle: {center: [24, 0], radius: 1.2}
  - circle: {center: [24, -6], radius: 0.5}
  - circle: {center: [24.5, 6], radius: 0.8}
  - circle: {center: [27.5, -3.5], radius: 0.9}
  - circle: {center: [27, 3], radius: 0.6}
  - circle: {center: [28, 8.5], radius: 1.0}
  - circle: {center: [28, -8.5], radius: 0.7}
  - circle: {center: [31, 0], radius: 0.8}
  - circle: {center: [31.5, -5.5], radius: 1.1}
  - circle: {center: [31, 5.5], radius: 0.9}
