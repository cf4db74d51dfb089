"""Writing figures as PNG files in this process: each drawn once (Agg), its encoding on a worker thread.

A figure costs its making and drawing (matplotlib: Python, holding the GIL) and its PNG encoding (zlib inside
Pillow, which releases the GIL). :class:`PngWriter` makes and draws a figure, copies its pixels, closes it and
hands the encoding to one worker thread, so the next figure is drawn while the last one is compressed. The pixels
are written as RGB when the figure is opaque (a quarter less to compress than matplotlib's RGBA), at zlib level
:data:`PNG_COMPRESSION`. Python's cyclic garbage collector is paused while a figure is made and drawn
(:func:`collector_paused`). Another process can draw figures meanwhile: :mod:`drake_mapp.report.drawing`.

Takes matplotlib figures (callables making them) and paths; gives the paths written and the seconds each took.
"""

from __future__ import annotations

import gc
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from contextlib import contextmanager
from pathlib import Path

import numpy as np

FIGURE_DPI = 120
"""Pixels per inch of the written figures (a 8.2 x 6.5 in map is 984 x 780 pixels)."""

DRAWING = {"text.hinting": "no_hinting"}
"""matplotlib settings while a figure is drawn for its file (not for a user's own figures): FreeType's
auto-hinter skipped, about 15 % of a map figure's drawing; the text stays sharp at :data:`FIGURE_DPI`."""

PNG_COMPRESSION = 1
"""zlib level of the PNGs. As RGB at level 1 the paper mission's maps encode in about 0.7 of the time of
matplotlib's RGBA at level 3, and the files are 5-10 % smaller (large flat areas)."""


@contextmanager
def collector_paused() -> Iterator[None]:
    """Python's cyclic garbage collector off inside the block (as it was after). A figure is thousands of young
    objects linked in cycles that all live until it is closed; every automatic collection while it is made and
    drawn scans them again, and one of them a whole planned mission's objects: measured on the paper mission's
    six figures, 0.11-0.28 s of collections in 0.67-0.89 s of CPU (and one of 0.12 s while ``plan.json`` was
    written, of 0.005 s without it). The block's garbage is collected by the next automatic collection after it."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def figure_pixels(figure) -> np.ndarray:
    """The figure drawn once at :data:`FIGURE_DPI`: a copy of its pixels, (height, width, 4) RGBA. A figure whose
    canvas is not Agg's (a GUI backend's own) is drawn on an Agg canvas of its own."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    figure.set_dpi(FIGURE_DPI)
    canvas = figure.canvas if isinstance(figure.canvas, FigureCanvasAgg) else FigureCanvasAgg(figure)
    with matplotlib.rc_context(DRAWING):
        canvas.draw()
    return np.array(canvas.buffer_rgba())  # one contiguous copy; dropping the alpha is the encoder's work


def encode_png(pixels: np.ndarray, path: str | Path) -> Path:
    """Write ``pixels`` (RGBA or RGB, uint8) to ``path`` as a PNG tagged with :data:`FIGURE_DPI`: RGB when every
    pixel is opaque (Pillow drops the alpha without holding the GIL)."""
    import matplotlib
    from PIL import Image
    from PIL.PngImagePlugin import PngInfo

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    info = PngInfo()
    info.add_text("Software", f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/ (drake_mapp)")
    image = Image.fromarray(pixels, "RGB" if pixels.shape[2] == 3 else "RGBA")
    if image.mode == "RGBA" and image.getchannel("A").getextrema()[0] == 255:
        image = image.convert("RGB")
    image.save(path, format="png", compress_level=PNG_COMPRESSION, dpi=(FIGURE_DPI, FIGURE_DPI), pnginfo=info)
    return path


class PngWriter:
    """Figures to PNG files in this process: ``write(path, make)`` makes the figure (``make()`` returns it) and
    draws it now, its encoding and writing on a worker thread; :meth:`finish` waits for the files and gives
    ``(path, seconds)`` for every figure in the order written (seconds: making, drawing, encoding and writing it).
    A context manager (stops the thread). An error making or drawing a figure is raised by :meth:`write`, one
    encoding or writing it by :meth:`finish`."""

    def __init__(self) -> None:
        self._written: list[tuple[Path, float, Future]] = []
        self._pool: ThreadPoolExecutor | None = None

    def write(self, path: str | Path, make: Callable) -> None:
        import matplotlib.pyplot as plt

        if self._pool is None:
            self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="drake_mapp-png")
        started = time.perf_counter()
        with collector_paused():
            figure = make()
            try:
                pixels = figure_pixels(figure)
            finally:
                plt.close(figure)
        path = Path(path)
        self._written.append((path, time.perf_counter() - started, self._pool.submit(_timed_encode, pixels, path)))

    def finish(self) -> list[tuple[Path, float]]:
        written, self._written = self._written, []
        return [(path, drawn + future.result()) for path, drawn, future in written]

    def __enter__(self) -> PngWriter:
        return self

    def __exit__(self, *exc) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None


def _timed_encode(pixels: np.ndarray, path: Path) -> float:
    started = time.perf_counter()
    encode_png(pixels, path)
    return time.perf_counter() - started
