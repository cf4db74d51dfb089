"""Writing figures as PNG files: each drawn once (Agg) on the caller's thread, encoded and written on a worker.

A figure costs its drawing (matplotlib, Python, holds the GIL) and its PNG encoding (zlib inside Pillow, which
releases the GIL). :class:`PngWriter` draws a figure, copies its pixels, closes it and hands the encoding to one
worker thread, so the next figure is drawn while the last one is compressed (on the paper mission the encoding
is about a quarter of a figure's time). The pixels are written as RGB when the figure is opaque (a quarter less
to compress than matplotlib's RGBA), at zlib level :data:`PNG_COMPRESSION`.

Takes matplotlib figures and paths; gives the paths written and the seconds each took (drawing + encoding).
"""

from __future__ import annotations

import time
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path

import numpy as np

FIGURE_DPI = 120
"""Pixels per inch of the written figures (a 8.2 x 6.5 in map is 984 x 780 pixels)."""
PNG_COMPRESSION = 1
"""zlib level of the PNGs: level 1 encodes these figures (large flat areas) in about 0.7 of level 3's time,
files about 3 % larger (tests/report/test_png.py reads them back)."""


def figure_pixels(figure) -> np.ndarray:
    """The figure drawn once at :data:`FIGURE_DPI`: its pixels, (height, width, 3) RGB when it is opaque, else
    (height, width, 4) RGBA. A figure whose canvas is not Agg's (a GUI backend's own) is drawn on an Agg canvas
    of its own."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    figure.set_dpi(FIGURE_DPI)
    canvas = figure.canvas if isinstance(figure.canvas, FigureCanvasAgg) else FigureCanvasAgg(figure)
    canvas.draw()
    rgba = np.asarray(canvas.buffer_rgba())
    return np.array(rgba[..., :3]) if rgba[..., 3].min() == 255 else np.array(rgba)


def encode_png(pixels: np.ndarray, path: str | Path) -> Path:
    """Write ``pixels`` (RGB or RGBA, uint8) to ``path`` as a PNG tagged with :data:`FIGURE_DPI`."""
    import matplotlib
    from PIL import Image
    from PIL.PngImagePlugin import PngInfo

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    info = PngInfo()
    info.add_text("Software", f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/ (drake_mapp)")
    image = Image.fromarray(pixels, "RGB" if pixels.shape[2] == 3 else "RGBA")
    image.save(path, format="png", compress_level=PNG_COMPRESSION, dpi=(FIGURE_DPI, FIGURE_DPI), pnginfo=info)
    return path


class PngWriter:
    """Figures to PNG files, encoded on one worker thread; a context manager that waits for every file on exit.

    ``write(path, draw)`` makes the figure (``draw()``), draws it, closes it and queues its encoding;
    ``finish()`` waits for the files queued so far and gives ``(path, seconds)`` for each, in the order queued
    (seconds: making and drawing the figure plus encoding and writing it). An encoding error is raised there.
    """

    def __init__(self) -> None:
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="drake_mapp-png")
        self._queued: list[tuple[Path, float, Future]] = []

    def write(self, path: str | Path, draw) -> None:
        import matplotlib.pyplot as plt

        started = time.perf_counter()
        figure = draw()
        try:
            pixels = figure_pixels(figure)
        finally:
            plt.close(figure)
        drawn = time.perf_counter() - started
        self._queued.append((Path(path), drawn, self._pool.submit(_timed_encode, pixels, Path(path))))

    def finish(self) -> list[tuple[Path, float]]:
        queued, self._queued = self._queued, []
        return [(path, drawn + future.result()) for path, drawn, future in queued]

    def __enter__(self) -> PngWriter:
        return self

    def __exit__(self, *exc) -> None:
        try:
            if exc[0] is None:
                self.finish()
        finally:
            self._pool.shutdown(wait=True)


def _timed_encode(pixels: np.ndarray, path: Path) -> float:
    started = time.perf_counter()
    encode_png(pixels, path)
    return time.perf_counter() - started
