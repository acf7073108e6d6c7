"""The animation shows the result it is given, frame by frame, and its GIF is whole.

Each check reads the matplotlib objects (Agg backend) or the written file, and names the
mistake it would catch: frames off by one sample, a path drawn from the wrong run, a GIF
left half-written under its final name.
"""

import dataclasses
import inspect
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from numpydoc.docscrape import NumpyDocString  # noqa: E402
from PIL import Image  # noqa: E402

from polarsmc.outputs import animation
from polarsmc import scenario, scenarios, simulate  # noqa: E402
from polarsmc.outputs.animation import animate, frame_indices, jshtml, write_gif  # noqa: E402


@pytest.fixture(scope="module")
def s4():
    """Scenario 4 (the circle), its 30 s horizon, recorded every 10 ms."""
    return simulate(scenario(4), seed=0, record_interval=0.01)


@pytest.fixture(scope="module")
def two():
    """Scenarios 1 and 4, 3 s: two runs whose paths differ."""
    return simulate(scenarios([1, 4]), seed=0, duration=3.0, record_interval=0.01)


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def test_a_30_s_run_is_301_frames_at_the_default_step(s4):
    assert s4.time[-1] == pytest.approx(30.0)
    anim = animate(s4)
    assert len(anim.times) == len(anim.indices) == anim._save_count == 301
    assert np.allclose(anim.times, 0.1 * np.arange(301))
    assert np.allclose(s4.time[anim.indices], anim.times)


@pytest.mark.parametrize("step, window, n", [(0.5, None, 61), (0.05, (0, 10), 201),
                                             (0.01, (2.0, 3.0), 101), (0.3, (1, 2), 4)])
def test_frame_count(s4, step, window, n):
    idx = frame_indices(s4, step=step, window=window)
    assert len(idx) == n
    assert np.all(np.diff(idx) > 0)                   # no frame shown twice
    lo = 0.0 if window is None else window[0]
    assert np.allclose(s4.time[idx], lo + step * np.arange(n))


def test_a_run_that_stopped_early_has_frames_only_up_to_its_end(s4):
    stopped = dataclasses.replace(s4, t_end=np.array([2.0]))
    assert frame_indices(stopped, step=0.5).tolist() == [0, 50, 100, 150, 200]


def _centroid_and_heading(polygon):
    xy = polygon.get_xy()[:3]                         # a closed Polygon repeats vertex 0
    centre = xy.mean(axis=0)
    nose = xy[0] - centre
    return centre, np.arctan2(nose[1], nose[0])


@pytest.mark.parametrize("run", [0, 1])
@pytest.mark.parametrize("k", [0, 7, 29, -1])
def test_the_artists_show_the_positions_at_the_frames_time(two, run, k):
    anim = animate(two, run=run, step=0.1)
    anim.draw_frame(k)
    k = k % len(anim.times)
    j = int(np.flatnonzero(np.isclose(two.time, anim.times[k]))[0])
    for who, (x, y, th) in {"robot": ("x", "y", "theta"),
                            "reference": ("x_r", "y_r", "theta_r")}.items():
        want = np.array([two[x][run][j], two[y][run][j]])
        centre, heading = _centroid_and_heading(anim.artists[who])
        assert np.allclose(centre, want, atol=1e-9), who
        assert np.isclose(np.angle(np.exp(1j * (heading - two[th][run][j]))), 0,
                          atol=1e-9), who
        px, py = anim.artists[f"{who}_path"].get_data()
        assert len(px) == j + 1                       # every sample up to the frame
        assert np.allclose([px[-1], py[-1]], want)
        assert np.allclose(px, two[x][run][:j + 1])
    assert anim.artists["time"].get_text() == f"t = {anim.times[k]:6.2f} s"


def test_the_two_runs_differ(two):
    """The check above would see a path taken from the wrong run."""
    assert np.abs(two["x"][0] - two["x"][1]).max() > 1.0


def test_the_matplotlib_frame_sequence_drives_draw_frame(two):
    anim = animate(two, run=1, step=0.5)
    frames = list(anim.new_frame_seq())
    assert frames == list(range(len(anim.times))) == list(range(7))
    anim._func(frames[3])                             # what matplotlib calls per frame
    centre, _ = _centroid_and_heading(anim.artists["robot"])
    assert np.allclose(centre, [two["x"][1][150], two["y"][1][150]])


def test_the_gif_has_one_image_per_frame(s4, tmp_path):
    path = write_gif(s4, tmp_path / "s4.gif", step=0.5, window=(0, 5), fps=4, dpi=30)
    assert path == tmp_path / "s4.gif"
    with Image.open(path) as gif:
        assert gif.format == "GIF"
        assert gif.n_frames == 11
        assert gif.info["duration"] == 250
    assert [p.name for p in tmp_path.iterdir()] == ["s4.gif"]


def test_a_saved_frame_is_drawn_once_and_the_file_is_the_same(two, tmp_path, monkeypatch):
    """Saving skips matplotlib's extra draw of each frame (the writer draws it again):
    the GIF has the same bytes as with both draws, from half the drawing."""
    from matplotlib.animation import FuncAnimation
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    draws = []
    real = FigureCanvasAgg.draw
    monkeypatch.setattr(FigureCanvasAgg, "draw",
                        lambda self, *a, **k: (draws.append(1), real(self, *a, **k))[1])
    once = write_gif(two, tmp_path / "once.gif", step=0.5, fps=4, dpi=30).read_bytes()
    n_once = len(draws)
    monkeypatch.setattr(animation.RobotAnimation, "_post_draw", FuncAnimation._post_draw)
    draws.clear()
    twice = write_gif(two, tmp_path / "twice.gif", step=0.5, fps=4, dpi=30).read_bytes()
    assert once == twice
    frames = 7                                        # 0, 0.5, ..., 3 s
    assert n_once <= frames + 2 and len(draws) >= 2 * frames, (n_once, len(draws))


class _Boom(Exception):
    pass


@pytest.mark.parametrize("when", ["grab", "finish"])
def test_a_failing_write_leaves_no_partial_file(s4, tmp_path, monkeypatch, when):
    path = tmp_path / "s4.gif"
    frames = []
    real_grab, real_finish = animation._GifWriter.grab_frame, animation._GifWriter.finish

    def grab(self, **kw):
        real_grab(self, **kw)
        frames.append(1)
        if when == "grab" and len(frames) == 3:
            raise _Boom

    def finish(self):
        real_finish(self)                             # the temporary file is complete
        assert Path(self.outfile).stat().st_size > 0
        raise _Boom

    monkeypatch.setattr(animation._GifWriter, "grab_frame", grab)
    monkeypatch.setattr(animation._GifWriter, "finish", finish)
    with pytest.raises(_Boom):
        write_gif(s4, path, step=1.0, window=(0, 5), dpi=20)
    assert list(tmp_path.iterdir()) == []             # neither the GIF nor a temporary
    path.write_bytes(b"old")
    with pytest.raises(_Boom):
        write_gif(s4, path, step=1.0, window=(0, 5), dpi=20)
    assert path.read_bytes() == b"old"                # an earlier file is kept as it was
    assert [p.name for p in tmp_path.iterdir()] == ["s4.gif"]


@pytest.mark.parametrize("kwargs, name", [
    (dict(run=2), "run"), (dict(run=True), "run"), (dict(run=0.0), "run"),
    (dict(step=0.0), "step"), (dict(step=float("nan")), "step"),
    (dict(step=0.001), "step"),                       # finer than the record interval
    (dict(step="0.1"), "step"), (dict(fps=0), "fps"), (dict(fps=float("inf")), "fps"),
    (dict(window=(5.0, 1.0)), "window"), (dict(window=(-1.0, 1.0)), "window"),
    (dict(window="ab"), "window"), (dict(window=(1.0,)), "window"),
    (dict(window=(40.0, 50.0)), "window"), (dict(size=-1.0), "size"),
    (dict(size=[1.0]), "size"),
])
def test_bad_arguments_raise_value_error_naming_them(two, kwargs, name):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        animate(two, **kwargs)


@pytest.mark.parametrize("kwargs, name", [(dict(fps=-1), "fps"), (dict(dpi=0), "dpi"),
                                          (dict(step=-0.1), "step")])
def test_bad_gif_arguments_raise_before_anything_is_written(two, tmp_path, kwargs, name):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        write_gif(two, tmp_path / "a.gif", **kwargs)
    with pytest.raises(ValueError, match=r"\bpath\b"):
        write_gif(two, tmp_path / "a.png")
    assert list(tmp_path.iterdir()) == []


def test_a_summary_only_result_is_refused():
    r = simulate(scenario(4), duration=0.5, record_interval=None)
    with pytest.raises(ValueError, match="record_interval"):
        animate(r)


def test_the_player_embeds_every_frame_and_fetches_nothing(two):
    anim = animate(two, step=0.5)
    html = jshtml(anim, dpi=20)
    assert len(re.findall(r"data:image/png;base64,", html)) == len(anim.times) == 7
    assert not re.search(r"(src|href)=[\"']?(https?:)?//", html)
    assert "font-awesome" in anim.to_jshtml()         # what the plain player links to
    with pytest.raises(ValueError, match="default_mode"):
        jshtml(anim, default_mode="bounce")


@pytest.mark.parametrize("func", [animate, frame_indices, write_gif, jshtml,
                                  animation.triangle])
def test_every_argument_is_documented(func):
    doc = NumpyDocString(inspect.getdoc(func))
    names = {n.strip() for p in doc["Parameters"] for n in p.name.split(",")}
    missing = set(inspect.signature(func).parameters) - names
    assert not missing
    assert doc["Returns"]


def test_the_player_html_is_the_same_in_every_run(two, monkeypatch):
    """matplotlib names the player by a random uuid; nbval compares the book's stored
    outputs with a fresh execution's, so the HTML must not change between runs."""
    anim = animate(two, step=1.0)
    monkeypatch.setattr(animation, "_PLAYERS", [])
    first = jshtml(anim, dpi=20)
    monkeypatch.setattr(animation, "_PLAYERS", [])
    assert jshtml(anim, dpi=20) == first              # a fresh kernel: the same page
    ids = {jshtml(anim, dpi=20), jshtml(anim, dpi=20)}
    assert len(ids) == 2                              # two players on a page: two names
    plain = anim.to_jshtml()
    assert re.search(r"_anim_img[0-9a-f]{32}\b", plain)       # matplotlib's, random
