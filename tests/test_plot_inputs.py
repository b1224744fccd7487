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
    ((np.zeros((0, 5, 2)), 16.0), {}, "^positions holds no snapshot"),
])
def test_power_spectrum_refuses_bad_input(args, kw, words):
    with pytest.raises(gs.ParameterError, match=words):
        power_spectrum(*args, **kw)


@pytest.mark.parametrize("kw, words", [
    (dict(L=10**400), r"^L = 1\S+ is out of range: a finite number, 0 < L"),
    (dict(L="16"), r"^L = '16' must be a number"),
    (dict(L=True), r"^L = True must be a number"),
    (dict(cell_width=10**400), r"^cell_width = 1\S+ is out of range"),
    (dict(cell_width=1e-300), r"^grid = 9223372036854775808 is out of range: 8 <= grid <= "
                              r"4096 cells per side \(L / cell_width"),
    (dict(grid="64"), r"^grid = '64' must be an integer, 8 <= grid <= 4096"),
    (dict(grid=64.0), r"^grid = 64.0 must be an integer"),
    (dict(grid=True), r"^grid = True must be an integer"),
    (dict(filter_half_width="5"), r"^filter_half_width = '5' must be an integer"),
    (dict(filter_half_width=10**30), r"^filter_half_width = 1\S+ is out of range: 0 <= "
                                     r"filter_half_width <= 12 cells \(less than half the grid"),
    (dict(filter_half_width=-1), r"^filter_half_width = -1 is out of range"),
    (dict(ic=10**400), r"^ic = 1\S+ is out of range: a finite number, 1e-06 <= ic <= 1000000"),
    (dict(ic="1"), r"^ic = '1' must be a number"),
    (dict(ic=1e-308), r"^ic = 1e-308 is out of range"),  # its filter is NaN
    (dict(exact="no"), r"^exact = 'no' must be True or False"),
])
def test_power_spectrum_names_a_bad_number(kw, words):
    args = {"positions": P, "L": 16.0, **kw}
    with pytest.raises(gs.ParameterError, match=words):
        power_spectrum(**args)


@pytest.mark.parametrize("kw, words", [
    (dict(L=10**400), r"^L = 1\S+ is out of range: a finite number, 0 < L"),
    (dict(L="16"), r"^L = '16' must be a number"),
    (dict(L=True), r"^L = True must be a number"),
    (dict(offset=10**400), r"^offset = 1\S+ is out of range: a finite number"),
    (dict(offset=-(10**400)), r"^offset = -1\S+ is out of range"),
    (dict(offset="5"), r"^offset = '5' must be a number"),
    (dict(offset=True), r"^offset = True must be a number"),
    (dict(values=np.ones(59)), r"^values must have shape \(60,\)"),
    (dict(values=np.ones(60), value_range="ab"), r"^value_range = 'ab' must be a sequence"),
    (dict(values=np.ones(60), value_range=(0.0, NAN)), r"^value_range = .* two finite"),
    (dict(values=np.ones(60), value_range=(0.0,)), r"^value_range = .* two finite"),
    (dict(diameters=np.ones(3)), r"^diameters must have shape \(60,\)"),
])
def test_snapshot_names_a_bad_number(kw, words):
    pytest.importorskip("matplotlib")
    from granshear.plot.microstructure import snapshot

    args = {"positions": P, "L": 16.0, **kw}
    with pytest.raises(gs.ParameterError, match=words):
        snapshot(**args)


@pytest.mark.parametrize("args, words", [
    ((P, 0.0, 0.0, None, 0.0, 16.0), r"^L = 0.0 is out of range"),
    ((P, 10**400, 0.0, None, 0.0, 16.0), r"^L = 1\S+ is out of range"),
    ((P, 16.0, "1", None, 0.0, 16.0), r"^offset = '1' must be a number"),
    ((P, 16.0, 0.0, None, "0", 16.0), r"^lo = '0' must be a number"),
    ((P, 16.0, 0.0, None, -(10**400), 16.0), r"^lo = -1\S+ is out of range"),
    ((P, 16.0, 0.0, None, 0.0, NAN), r"^hi = nan is out of range"),
])
def test_sliding_images_names_a_bad_number(args, words):
    from granshear.plot.microstructure import sliding_images

    with pytest.raises(gs.ParameterError, match=words):
        sliding_images(*args)


def test_spectrum_picture_needs_a_spectrum():
    pytest.importorskip("matplotlib")
    from granshear.plot.microstructure import spectrum

    with pytest.raises(gs.ParameterError, match="^spec = 5 must be a granshear.spectrum.Spectrum"):
        spectrum(5)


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
    (dict(dpi=10**400), r"^dpi = 1\S+ is out of range"),
    (dict(dpi=True), r"^dpi = True must be a number"),
    (dict(fps=True), r"^fps = True must be a number"),
    (dict(fps=0), r"^fps = 0 is out of range"),
    (dict(margin=2), r"^margin = 2 is out of range"),
    (dict(L=10**400), r"^L = 1\S+ is out of range: a finite number, 0 < L \(give the side"),
    (dict(L="16"), r"^L = '16' must be a number"),
    (dict(L=True), r"^L = True must be a number"),
    (dict(shear_rate="1"), r"^shear_rate = '1' must be a number"),
    (dict(shear_rate=10**400), r"^shear_rate = 1\S+ is out of range"),
    (dict(shear_rate=-1.0), r"^shear_rate = -1.0 is out of range"),
    (dict(progress="no"), r"^progress = 'no' must be True or False \(or None"),
])
def test_animation_options_are_checked_before_drawing(tmp_path, kw, words):
    pytest.importorskip("matplotlib")
    from granshear.plot import animate

    frames = [dict(positions=P, offset=0.0, time=0.0)]
    args = {"path": tmp_path / "a.gif", "L": 16.0, **kw}
    with pytest.raises(gs.ParameterError, match=words):
        animate(frames, **args)
