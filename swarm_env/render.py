"""Pictures of a world: a top-down contour plot of ``C`` with the target boundary and the agents
with their links (2D), or a 3D view of the sphere, the curve and the swarm.

matplotlib is imported lazily, so the env runs without it; rendering without it raises an
``ImportError`` that says what to install.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def _pyplot():
    try:
        import matplotlib

        if matplotlib.get_backend().lower() not in ("agg",) and not _has_display():
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ImportError("rendering needs matplotlib: pip install matplotlib") from exc
    return plt


def _has_display() -> bool:
    import os

    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


class Renderer:
    """Draws env ``env_index`` of a :class:`~swarm_env.world.World`."""

    def __init__(self, world, env_index: int = 0, size: tuple[float, float] = (5.0, 5.0), dpi: int = 80) -> None:
        self.world = world
        self.env_index = env_index
        self.size = size
        self.dpi = dpi
        self.fig = None
        self.trails: list[np.ndarray] = []

    def _extent(self) -> float:
        w, e = self.world, self.env_index
        live = w.positions[e][w.alive[e]]
        far = float(np.abs(live).max()) if live.size else 0.0
        return 1.15 * max(w.target.extent(float(w.t[e])), far, 1.0)

    def draw(self, ax=None, trails: Sequence[np.ndarray] | None = None, title: str | None = None):
        """Draw the current state on ``ax`` (a new figure if None); returns the axes. Each part of
        the scenario draws what it shows (:meth:`swarm_env.parts.base.Part.draw`): the target its
        boundary, the topology its links."""
        plt = _pyplot()
        w, e = self.world, self.env_index
        if ax is None:
            fig = plt.figure(figsize=self.size, dpi=self.dpi)
            ax = fig.add_subplot(111, projection="3d" if w.dim == 3 else None)
        ext = self._extent()
        box = w.target.view_box() if w.dim == 2 else None
        box = box or (-ext, ext, -ext, ext)
        if w.dim == 2:
            xx, yy = np.meshgrid(np.linspace(box[0], box[1], 120), np.linspace(box[2], box[3], 120))
            pts = np.stack([xx.ravel(), yy.ravel()], axis=-1)[None]
            c, _ = w.env_field(e).evaluate(pts, w.t[e : e + 1])
            ax.contour(xx, yy, c[0].reshape(xx.shape), levels=12, cmap="viridis", linewidths=0.7)
        for part in w.config.parts().values():
            part.draw(ax, w, e, ext)
        for trail in trails or []:
            ax.plot(*trail.T, "-", lw=0.6 if w.dim == 2 else 0.5, alpha=0.7)
        live = w.positions[e][w.alive[e]]
        ax.scatter(*live.T, s=14, c="k", zorder=3)
        if w.dim == 2:
            ax.set_xlim(box[0], box[1])
            ax.set_ylim(box[2], box[3])
            ax.set_aspect("equal")
        else:
            lim = 1.2 * max(w.target.extent(float(w.t[e])), 1.0)
            ax.set_xlim(-lim, lim)
            ax.set_ylim(-lim, lim)
            ax.set_zlim(-lim, lim)
        ax.set_title(title or f"{w.config.name}  t = {w.t[e]:.2f}", fontsize=9)
        return ax

    def to_rgb(self, ax) -> np.ndarray:
        """The figure of ``ax`` as a ``uint8`` array ``(H, W, 3)``."""
        fig = ax.figure
        fig.canvas.draw()
        rgba = np.asarray(fig.canvas.buffer_rgba())
        return rgba[..., :3].copy()

    def render(self, mode: str):
        """``rgb_array``: return the frame; ``human``: show it in a window."""
        plt = _pyplot()
        if mode == "rgb_array":
            ax = self.draw()
            frame = self.to_rgb(ax)
            plt.close(ax.figure)
            return frame
        if self.fig is None:
            self.fig = plt.figure(figsize=self.size, dpi=self.dpi)
        self.fig.clf()
        ax = self.fig.add_subplot(111, projection="3d" if self.world.dim == 3 else None)
        self.draw(ax)
        plt.pause(0.001)
        return None

    def close(self) -> None:
        if self.fig is not None:
            _pyplot().close(self.fig)
            self.fig = None


class RenderingMixin:
    """``render()`` and ``close()`` for an env with ``world`` and ``render_mode`` attributes
    (the ParallelEnv and the central view share them)."""

    _renderer: Renderer | None = None

    def render(self):
        if self.render_mode is None:
            import gymnasium

            gymnasium.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        if self._renderer is None:
            self._renderer = Renderer(self.world)
        return self._renderer.render(self.render_mode)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def save_gif(frames: Sequence[np.ndarray], path: str, fps: int = 15) -> None:
    """Write ``uint8`` RGB frames as an animated GIF (Pillow ships with matplotlib)."""
    from PIL import Image

    images = [Image.fromarray(f) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
