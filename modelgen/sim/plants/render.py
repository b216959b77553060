"""Offscreen pictures of a MuJoCo case: PNG frames and an animated GIF, with no display.

MuJoCo renders through EGL (Mesa's ``libegl-mesa0`` and ``libgl1-mesa-dri`` on Debian; the
default here) or OSMesa (``libosmesa6``), chosen by the environment variable ``MUJOCO_GL``
(``egl`` or ``osmesa``) before MuJoCo is first imported. :class:`CaseRenderer` is an observer
of :func:`modelgen.sim.loop.simulate`: every ``every`` seconds of simulated time it renders the
MuJoCo plant's state from the model's ``overview`` camera, stamps the time and the internal
force on it, and writes ``frames/frame_NNNN.png``; :meth:`CaseRenderer.finish` writes
``case.gif`` from the frames (``speed`` times faster than real time).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from modelgen.errors import NnvsicError

__all__ = ["CaseRenderer"]


class CaseRenderer:
    """Render a MuJoCo plant into PNG frames while a case runs, then an animated GIF.

    Parameters
    ----------
    out
        Folder of the case; the frames go into ``out / "frames"``, the GIF is
        ``out / "case.gif"``.
    every
        Simulated time between two frames (s).
    size
        Width and height of a frame (pixels).
    speed
        Playback speed of the GIF against simulated time.
    gif_width
        Width of the GIF (pixels; the frames are scaled down to it).

    Raises
    ------
    NnvsicError
        Bad argument (checked before anything is rendered).
    """

    def __init__(self, out: Path, *, every: float = 0.5, size: tuple[int, int] = (640, 480),
                 speed: float = 10.0, gif_width: int = 400) -> None:
        if not every > 0.0:
            raise NnvsicError(f"--render-every must be > 0 s, got {every:g}")
        if min(size) < 16 or max(size) > 1280:
            raise NnvsicError(f"render size must be 16..1280 pixels, got {size[0]}x{size[1]}")
        self.out = out
        self.every = float(every)
        self.size = size
        self.speed = float(speed)
        self.gif_width = int(gif_width)
        self.frames: list[Path] = []
        self._renderer: Any = None
        self._next = 0.0

    def _open(self, plant: Any) -> None:
        from modelgen.sim.plants.mujoco import require_mujoco

        mj = require_mujoco()
        try:
            self._renderer = mj.Renderer(plant.model, height=self.size[1], width=self.size[0])
        except Exception as exc:  # noqa: BLE001 - any GL failure is the same user-facing error
            gl = os.environ.get("MUJOCO_GL", "egl")
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise NnvsicError(f"offscreen rendering failed (MUJOCO_GL={gl}): {first}; EGL needs "
                              "libegl1, libegl-mesa0 and libgl1-mesa-dri, OSMesa libosmesa6"
                              ) from exc
        (self.out / "frames").mkdir(parents=True, exist_ok=True)

    def __call__(self, plant: Any, k: int) -> None:
        """Observer of :func:`modelgen.sim.loop.simulate`: render when a frame is due."""
        if not hasattr(plant, "model"):
            raise NnvsicError("rendering needs the MuJoCo plant (--plant mujoco)")
        if self._renderer is None:
            self._open(plant)
        if plant.t + 1e-9 < self._next:
            return
        self._next += self.every
        r = self._renderer
        r.update_scene(plant.data, camera="overview")
        img = np.asarray(r.render())
        from PIL import Image, ImageDraw

        pic = Image.fromarray(img)
        draw = ImageDraw.Draw(pic)
        draw.text((10, 8), f"t = {plant.t:5.1f} s   squeeze {plant.squeeze():5.1f} N",
                  fill=(20, 20, 20))
        path = self.out / "frames" / f"frame_{len(self.frames):04d}.png"
        pic.save(path)
        self.frames.append(path)

    def close(self) -> None:
        """Free the GL context."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def finish(self) -> list[Path]:
        """Write ``case.gif`` from the frames and return every file written."""
        self.close()
        if not self.frames:
            return []
        from PIL import Image

        w = min(self.gif_width, self.size[0])
        h = max(1, round(self.size[1] * w / self.size[0]))
        pics = [Image.open(p).convert("RGB").resize((w, h), Image.Resampling.LANCZOS)
                .quantize(colors=128, method=Image.Quantize.MEDIANCUT) for p in self.frames]
        gif = self.out / "case.gif"
        ms = max(20, round(1000.0 * self.every / self.speed))
        pics[0].save(gif, save_all=True, append_images=pics[1:], duration=ms, loop=0,
                     optimize=True)
        return [*self.frames, gif]
