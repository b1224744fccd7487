"""Bad input to the spectrum and the pictures is a ParameterError naming what is wrong, never
a numpy or matplotlib error or a picture of nothing."""

import numpy as np
import pytest

import granshear as gs
from granshear.spectrum import power_spectrum

P = np.random.default_rng(0).uniform(0.0, 16.0, (60, 2))
NAN = float("nan")


@pytest.mark.parametrize("args, kw, words", [
    ((P, 0.5), {}, "grid = 1 is out of range: 8 <= grid <= 4096"),
    ((P, 16.0), dict(grid=5000), "grid = 5000 is out of range"),
    ((np.zeros((0, 2)), 16.0), {}, "J >= 1 disks"),
    ((np.full((3, 2), NAN), 16.0), {}, "every coordinate must be finite"),
    ((P, NAN), {}, "L = nan"),
])
def test_power_spectrum_refuses_bad_input(args, kw, words):
    with pytest.raises(gs.ParameterError, match=words):
        power_spectrum(*args, **kw)


def test_pictures_refuse_bad_input(tmp_path):
    pytest.importorskip("matplotlib")
    from granshear.plot.microstructure import snapshot
    from granshear.plot.size import profile_snapshot

    cases = [
        (lambda: snapshot(P, 16.0, offset=NAN), "offset = nan"),
        (lambda: snapshot(np.full((3, 2), NAN), 16.0), "every coordinate must be finite"),
        (lambda: profile_snapshot(P, P, 16.0, strips=-3), "strips = -3 is out of range"),
        (lambda: profile_snapshot(P, P, 16.0, strips=0), "strips = 0 is out of range"),
        (lambda: profile_snapshot(np.zeros((0, 2)), np.zeros((0, 2)), 16.0), "J >= 1"),
        (lambda: profile_snapshot(P, P, NAN), "L = nan"),
        (lambda: profile_snapshot(P, P, 16.0, gamma=0.0), "gamma = 0.0"),
    ]
    for draw, words in cases:
        with pytest.raises(gs.ParameterError, match=words):
            draw()
    r = gs.simulate(nu=0.3, e=0.5, L=16.0, seed=1, collisions_per_disk=30,
                    measure=("stress", "spectrum"), progress=False)
    for zoom in (0, -1.0, NAN, 10**400, True, "1"):
        with pytest.raises(gs.ParameterError, match="^zoom = "):
            r.plot_spectrum(zoom=zoom)
    with pytest.raises(gs.ParameterError, match="^path = 5 must be a path"):
        r.plot_spectrum(path=5)
    assert r.plot_spectrum(zoom=0.5, path=tmp_path / "s.png") is not None


@pytest.mark.parametrize("bad", [5, True, b"a.png", ["a.png"]])
def test_pictures_name_a_path_that_is_not_one(bad):
    pytest.importorskip("matplotlib")
    from granshear.plot.microstructure import snapshot
    from granshear.plot.size import profile_snapshot

    for draw in (lambda: snapshot(P, 16.0, path=bad),
                 lambda: profile_snapshot(P, P, 16.0, path=bad)):
        with pytest.raises(gs.ParameterError, match=r"^path = .* must be a path \(str or "
                                                    r"os.PathLike\) \(or None: not saved\)"):
            draw()


@pytest.mark.parametrize("kw, words", [
    (dict(path=None), r"^path = None must be a path \(str or os.PathLike\)"),
    (dict(path=3), r"^path = 3 must be a path"),
    (dict(dpi=1), r"^dpi = 1 is out of range: a finite number, 10 <= dpi <= 1000"),
    (dict(dpi=10**400), r"^dpi = 1+0+ is out of range"),
    (dict(dpi=True), r"^dpi = True must be a number"),
    (dict(fps=True), r"^fps = True must be a number"),
    (dict(fps=0), r"^fps = 0 is out of range"),
    (dict(margin=2), r"^margin = 2 is out of range"),
])
def test_animation_options_are_checked_before_drawing(tmp_path, kw, words):
    pytest.importorskip("matplotlib")
    from granshear.plot import animate

    frames = [dict(positions=P, offset=0.0, time=0.0)]
    args = {"path": tmp_path / "a.gif", "L": 16.0, **kw}
    with pytest.raises(gs.ParameterError, match=words):
        animate(frames, **args)
