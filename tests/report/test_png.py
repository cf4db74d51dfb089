"""The figures' PNG writer: lossless pixels, the size and resolution asked, every figure written once in order and
closed, an error raised, and the garbage collector paused only while a figure is drawn."""

from __future__ import annotations

import gc

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from PIL import Image  # noqa: E402

from drake_mapp.report.png import FIGURE_DPI, PngWriter, collector_paused, encode_png, figure_pixels  # noqa: E402


def _figure(colour: str = "tab:red", *, transparent: bool = False):
    figure, ax = plt.subplots(figsize=(3.0, 2.0))
    ax.fill([0, 1, 1, 0], [0, 0, 1, 1], color=colour)
    if transparent:
        figure.patch.set_alpha(0.0)
    return figure


def test_an_opaque_figure_is_written_as_rgb_pixels_read_back_unchanged(tmp_path):
    figure = _figure()
    pixels = figure_pixels(figure)
    plt.close(figure)
    assert pixels.shape == (2 * FIGURE_DPI, 3 * FIGURE_DPI, 4)
    assert pixels[..., 3].min() == 255
    path = encode_png(pixels, tmp_path / "sub" / "a.png")
    with Image.open(path) as image:
        assert image.mode == "RGB"
        assert image.info["dpi"] == pytest.approx((FIGURE_DPI, FIGURE_DPI), abs=0.05)  # stored per metre
        read = np.asarray(image)
    assert np.array_equal(read, pixels[..., :3])
    red = np.array(matplotlib.colors.to_rgb("tab:red")) * 255
    assert (np.abs(read.reshape(-1, 3) - red).max(axis=1) <= 1).sum() > 1000  # the square is there, in its colour


def test_a_transparent_figure_keeps_its_alpha(tmp_path):
    figure = _figure(transparent=True)
    pixels = figure_pixels(figure)
    plt.close(figure)
    assert pixels.shape[2] == 4 and pixels[..., 3].min() == 0
    with Image.open(encode_png(pixels, tmp_path / "t.png")) as image:
        assert image.mode == "RGBA"
        assert np.array_equal(np.asarray(image), pixels)


def test_every_figure_is_written_once_in_the_order_written_and_closed(tmp_path):
    colours = ["tab:red", "tab:green", "tab:blue"]
    open_before = plt.get_fignums()  # another test on this worker may have left a figure of its own open
    with PngWriter() as png:
        for k, colour in enumerate(colours):
            png.write(tmp_path / f"f{k}.png", lambda c=colour: _figure(c))
        written = png.finish()
    assert [path.name for path, _ in written] == ["f0.png", "f1.png", "f2.png"]
    assert all(seconds > 0 for _, seconds in written)
    for k, colour in enumerate(colours):
        with Image.open(tmp_path / f"f{k}.png") as image:
            centre = np.asarray(image)[image.height // 2, image.width // 2]
        assert np.abs(centre - np.array(matplotlib.colors.to_rgb(colour)) * 255).max() <= 1
    assert plt.get_fignums() == open_before  # every figure the writer made is closed


def _always_fails():
    raise ValueError("a figure that cannot be drawn")


def test_a_figure_that_cannot_be_drawn_raises_its_error_and_writes_nothing(tmp_path):
    with PngWriter() as png, pytest.raises(ValueError, match="cannot be drawn"):
        png.write(tmp_path / "x.png", _always_fails)
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize("enabled", [True, False])
def test_the_collector_is_paused_while_a_figure_is_made_and_drawn_and_restored_after(tmp_path, enabled):
    seen = []

    def make():
        seen.append(gc.isenabled())
        return _figure()

    was = gc.isenabled()
    try:
        gc.enable() if enabled else gc.disable()
        with PngWriter() as png:
            png.write(tmp_path / "g.png", make)
            png.finish()
        assert seen == [False]
        assert gc.isenabled() == enabled
        with pytest.raises(ValueError), collector_paused():  # restored after an error too
            raise ValueError
        assert gc.isenabled() == enabled
    finally:
        gc.enable() if was else gc.disable()
