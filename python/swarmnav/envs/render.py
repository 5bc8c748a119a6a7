"""The rgb_array picture of an environment's current state, with the project's own drawing
(obstacles, targets and goal circles, robots at their true radius)."""
from __future__ import annotations

from typing import Any

import numpy as np


class Renderer:
    """One matplotlib figure per environment, redrawn for each frame."""

    def __init__(self, scenario, limits, size=(480, 480)):
        from ..pictures.plot import _pyplot, _style_axes, draw_obstacles, draw_targets, robot_colours

        plt = _pyplot()
        dpi = 80
        self.fig = plt.figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi)
        self.ax = self.fig.add_axes([0.08, 0.08, 0.9, 0.9])
        draw_obstacles(self.ax, scenario)
        draw_targets(self.ax, scenario)
        _style_axes(self.ax, limits, labels=False)
        self.colours = robot_colours(len(scenario.robot_table()))
        self.radius = scenario.robot_table().radius
        self.robots = None

    def frame(self, positions: np.ndarray) -> np.ndarray:
        from ..pictures.plot import draw_robots

        if self.robots is not None:
            self.robots.remove()
        self.robots = draw_robots(self.ax, positions, self.radius, self.colours)
        self.fig.canvas.draw()
        return np.asarray(self.fig.canvas.buffer_rgba())[..., :3].copy()

    def close(self) -> None:
        from ..pictures.plot import _pyplot

        _pyplot().close(self.fig)


def scene_box(scenario, pad: float = 3.0) -> tuple:
    """x and y limits holding the starts, the goals and the obstacles."""
    from ..pictures.plot import obstacle_patches

    pts = [scenario.robot_table().position, np.array([g.target for g in scenario.groups])]
    for kind, shape in obstacle_patches(scenario):
        if kind == "circle":
            (cx, cy), r = shape
            pts.append(np.array([[cx - r, cy - r], [cx + r, cy + r]]))
        else:
            pts.append(shape)
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0) - pad, allp.max(axis=0) + pad
    return (lo[0], hi[0]), (lo[1], hi[1])


class RgbArrayRendering:
    """render() and close() of both environments: an rgb_array frame of the world as it is now,
    drawn by one Renderer made on first use (self.sim, self.render_mode, self._renderer)."""

    sim: Any
    render_mode: Any
    _renderer: Any

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self.sim.world is None:
            raise RuntimeError("render() before reset()")
        if self._renderer is None:
            self._renderer = Renderer(self.sim.scenario, scene_box(self.sim.scenario))
        return self._renderer.frame(np.array(self.sim.world.positions))

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
