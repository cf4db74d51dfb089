"""Writing figures as PNG files: each drawn once (Agg), its encoding on a worker thread, and the figures handed
off to a forked helper process drawn there, on a second core.

A figure costs its making and drawing (matplotlib: Python, holding the GIL) and its PNG encoding (zlib inside
Pillow, which releases the GIL). :class:`PngWriter` draws a figure, copies its pixels, closes it and hands the
encoding to one worker thread, so the next figure is drawn while the last one is compressed. The pixels are
written as RGB when the figure is opaque (a quarter less to compress than matplotlib's RGBA), at zlib level
:data:`PNG_COMPRESSION`. Figures handed off (:meth:`PngWriter.hand_off`) are drawn by a forked helper while this
process writes the other files, when a core is free (:func:`helper_wanted`).

Takes matplotlib figures (callables making them) and paths; gives the paths written and the seconds each took.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path

import numpy as np

from drake_mapp.environment import second_core_for_a_fork

_log = logging.getLogger("drake_mapp.report")

FIGURE_DPI = 120
"""Pixels per inch of the written figures (a 8.2 x 6.5 in map is 984 x 780 pixels)."""

DRAWING = {"text.hinting": "no_hinting"}
"""matplotlib settings while a figure is drawn for its file (not for a user's own figures): FreeType's
auto-hinter skipped, about 15 % of a map figure's drawing; the text stays sharp at :data:`FIGURE_DPI`."""

PNG_COMPRESSION = 1
"""zlib level of the PNGs. As RGB at level 1 the paper mission's maps encode in about 0.7 of the time of
matplotlib's RGBA at level 3, and the files are 5-10 % smaller (large flat areas)."""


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


def helper_wanted() -> bool:
    """Whether a forked helper process may draw figures: a platform whose processes fork (Linux), as for the
    cover's helper (:mod:`drake_mapp.geometry.cover.speculation`), and CPU to spare (the last minute's load
    average, which counts this process, below the number of cores). Measured on the paper mission's first write
    (2 cores, shared): at load 1.7-2.0 the files took 1.20-1.60 s with a helper and 1.42-1.59 s without; at load
    2.1-2.2 about the same either way (1.43-1.65 s against 1.45-1.70 s), the helper only competing for the cores."""
    return second_core_for_a_fork() and os.getloadavg()[0] < (os.cpu_count() or 1)


class PngWriter:
    """Figures to PNG files: drawn in this process (their encoding on a worker thread) and, after
    :meth:`hand_off`, in a forked helper process too, on the second core. A context manager; stops the helper.

    ``write(path, draw)`` queues a figure (``draw()`` makes it). :meth:`hand_off` gives the figures queued so far
    to a forked helper (it inherits the plan and the imports, nothing is pickled), which draws and writes them
    while this process goes on. :meth:`finish` draws the rest here and gives ``(path, seconds)`` for every figure,
    in the order queued (seconds: making, drawing, encoding and writing it). A helper that cannot start, fails
    or takes longer than :data:`HELPER_TIMEOUT_S` costs only time: its figures are drawn here (an error in a
    figure is raised then, from here).
    """

    def __init__(self, *, helper: bool | None = None) -> None:
        self._helper_allowed = helper_wanted() if helper is None else helper
        self._jobs: list[tuple[Path, Callable]] = []
        self._helper = None
        self._pool: ThreadPoolExecutor | None = None

    def write(self, path: str | Path, draw: Callable) -> None:
        self._jobs.append((Path(path), draw))

    def hand_off(self) -> None:
        """Start drawing the figures queued so far in a forked helper (or leave them to :meth:`finish`)."""
        if not self._jobs or not self._helper_allowed or self._helper is not None or self._pool is not None:
            return  # the pool's thread must not exist when forking
        try:
            context = multiprocessing.get_context("fork")
            answers, answers_in = context.Pipe(duplex=False)
            process = context.Process(target=_draw_in_helper, args=(self._jobs, answers_in), daemon=True)
            process.start()
            answers_in.close()
        except (OSError, ValueError, AssertionError) as error:  # no fork here, or a daemon cannot have children
            _log.debug("figures drawn in this process only: no helper (%s)", error)
            return
        self._helper = (process, answers, self._jobs)
        self._jobs = []

    def finish(self) -> list[tuple[Path, float]]:
        jobs, self._jobs = self._jobs, []
        mine = [self._draw(path, draw) for path, draw in jobs]
        theirs = self._helper_results()
        mine = [(path, drawn + future.result()) for path, drawn, future in mine]
        return theirs + mine

    def _draw(self, path: Path, draw: Callable) -> tuple[Path, float, Future]:
        import matplotlib.pyplot as plt

        if self._pool is None:
            self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="drake_mapp-png")
        started = time.perf_counter()
        figure = draw()
        try:
            pixels = figure_pixels(figure)
        finally:
            plt.close(figure)
        return path, time.perf_counter() - started, self._pool.submit(_timed_encode, pixels, path)

    def _helper_results(self) -> list[tuple[Path, float]]:
        if self._helper is None:
            return []
        process, answers, jobs = self._helper
        self._helper = None
        answer = None
        try:
            if answers.poll(HELPER_TIMEOUT_S):
                answer = answers.recv()
        except (EOFError, OSError):
            pass
        finally:
            answers.close()
            _stop(process)
        if answer is not None and answer[0] == "ok":
            return [(Path(path), seconds) for path, seconds in answer[1]]
        _log.debug("the figure helper gave no figures (%s): drawn here", "timed out or stopped" if answer is None
                   else answer[1])
        drawn = [self._draw(path, draw) for path, draw in jobs]
        return [(path, seconds + future.result()) for path, seconds, future in drawn]

    def __enter__(self) -> PngWriter:
        return self

    def __exit__(self, *exc) -> None:
        if self._helper is not None:  # finish() was not reached: an error here, the helper's figures unwanted
            process, answers, _ = self._helper
            self._helper = None
            answers.close()
            process.kill()
            process.join()
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None


HELPER_TIMEOUT_S = 120.0
"""How long :meth:`PngWriter.finish` waits for the helper's figures before drawing them itself."""


def _draw_in_helper(jobs, answers) -> None:
    """The forked helper: draw and write ``jobs``, answer their seconds (or the error)."""
    try:
        with PngWriter(helper=False) as png:
            for path, draw in jobs:
                png.write(path, draw)
            answers.send(("ok", [(str(path), seconds) for path, seconds in png.finish()]))
    except Exception as error:  # told to the parent, which draws these figures itself and raises it there
        answers.send(("error", f"{type(error).__name__}: {error}"))
    finally:
        answers.close()


def _stop(process) -> None:
    process.join(timeout=5.0)
    if process.is_alive():
        process.kill()
        process.join()


def _timed_encode(pixels: np.ndarray, path: Path) -> float:
    started = time.perf_counter()
    encode_png(pixels, path)
    return time.perf_counter() - started
