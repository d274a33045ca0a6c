"""Pictures of a world: a top-down contour plot of ``C`` with the target boundary and the agents
with their links (2D), or a 3D view of the sphere, the curve and the swarm.

matplotlib is imported lazily, so the env runs without it; rendering without it raises an
``ImportError`` that says what to install.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from swarm_env.targets import CircleTarget, CurveTarget, LevelSetTarget, viviani_curve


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
        w = self.world
        target = w.target
        if isinstance(target, (CircleTarget, CurveTarget)):
            r = float(target.radius_at(w.t[self.env_index : self.env_index + 1])[0]) if isinstance(target, CircleTarget) else target.radius
        else:
            r = 2.0
        live = w.positions[self.env_index][w.alive[self.env_index]]
        far = float(np.abs(live).max()) if live.size else 0.0
        return 1.15 * max(r, far, 1.0)

    def draw(self, ax=None, trails: Sequence[np.ndarray] | None = None, title: str | None = None):
        """Draw the current state on ``ax`` (a new figure if None); returns the axes."""
        plt = _pyplot()
        w, e = self.world, self.env_index
        if ax is None:
            fig = plt.figure(figsize=self.size, dpi=self.dpi)
            ax = fig.add_subplot(111, projection="3d" if w.dim == 3 else None)
        if w.dim == 2:
            self._draw_2d(ax, trails)
        else:
            self._draw_3d(ax, trails)
        ax.set_title(title or f"{w.config.name}  t = {w.t[e]:.2f}", fontsize=9)
        return ax

    def _draw_2d(self, ax, trails) -> None:
        w, e = self.world, self.env_index
        ext = self._extent()
        g = np.linspace(-ext, ext, 120)
        xx, yy = np.meshgrid(g, g)
        pts = np.stack([xx.ravel(), yy.ravel()], axis=-1)[None]
        sub_field = _slice_field(w.field, e)
        c, _ = sub_field.evaluate(pts, w.t[e : e + 1])
        ax.contour(xx, yy, c[0].reshape(xx.shape), levels=12, cmap="viridis", linewidths=0.7)
        target = w.target
        if isinstance(target, CircleTarget):
            centre = target.centre_at(sub_field, w.t[e : e + 1])[0]
            r = float(target.radius_at(w.t[e : e + 1])[0])
            th = np.linspace(0, 2 * np.pi, 200)
            ax.plot(centre[0] + r * np.cos(th), centre[1] + r * np.sin(th), "r--", lw=1.2, label="target")
        elif isinstance(target, LevelSetTarget):
            ax.contour(xx, yy, c[0].reshape(xx.shape), levels=[target.c0], colors="r", linestyles="--", linewidths=1.2)
        for trail in trails or []:
            ax.plot(trail[:, 0], trail[:, 1], "-", lw=0.6, alpha=0.7)
        self._draw_agents(ax)
        ax.set_xlim(-ext, ext)
        ax.set_ylim(-ext, ext)
        ax.set_aspect("equal")

    def _draw_3d(self, ax, trails) -> None:
        w, e = self.world, self.env_index
        target = w.target
        centre = _slice_field(w.field, e).frame_offset(w.t[e : e + 1])[0]
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 30), np.linspace(0, np.pi, 15))
        r = getattr(target, "radius", 1.0)
        if isinstance(target, CircleTarget):
            r = float(target.radius_at(w.t[e : e + 1])[0])
        ax.plot_wireframe(
            centre[0] + r * np.cos(u) * np.sin(v), centre[1] + r * np.sin(u) * np.sin(v), centre[2] + r * np.cos(v),
            color="0.7", linewidth=0.3,
        )
        if isinstance(target, CurveTarget):
            curve = centre + target.radius * viviani_curve(np.linspace(0, 2 * np.pi, 300))[0]
            ax.plot(curve[:, 0], curve[:, 1], curve[:, 2], "r-", lw=1.5)
        for trail in trails or []:
            ax.plot(trail[:, 0], trail[:, 1], trail[:, 2], "-", lw=0.5, alpha=0.7)
        self._draw_agents(ax)
        lim = 1.2 * max(r, 1.0)
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_zlim(-lim, lim)

    def _draw_agents(self, ax) -> None:
        w, e = self.world, self.env_index
        pos = w.positions[e]
        alive = w.alive[e]
        if w.config.topology != "none" and w.sensing is not None:
            # draw each one-hop link once: ring slots 1, 2 are i-1, i+1; grid slots 1, 2, 5, 6
            slots = (2,) if w.config.topology == "ring" else (2, 6)
            for slot in slots:
                j = w.sensing.link_idx[e, :, slot]
                ok = w.sensing.link_mask[e, :, slot] & alive
                for i in np.flatnonzero(ok):
                    seg = np.stack([pos[i], pos[j[i]]])
                    ax.plot(*seg.T, color="tab:blue", lw=0.6, alpha=0.6)
        live = pos[alive]
        ax.scatter(*live.T, s=14, c="k", zorder=3)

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


def _slice_field(field, e: int):
    """A one-env view of a batched field."""
    import dataclasses

    return dataclasses.replace(
        field, centres=field.centres[e : e + 1], sigma=field.sigma[e : e + 1], weights=field.weights[e : e + 1]
    )


def save_gif(frames: Sequence[np.ndarray], path: str, fps: int = 15) -> None:
    """Write ``uint8`` RGB frames as an animated GIF (Pillow ships with matplotlib)."""
    from PIL import Image

    images = [Image.fromarray(f) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
