"""Bad input to the spectrum and the pictures is a ParameterError naming what is wrong, never
a numpy or matplotlib error or a picture of nothing."""

import contextlib
import signal

import numpy as np
import pytest

import granshear as gs
from granshear.spectrum import power_spectrum

P = np.random.default_rng(0).uniform(0.0, 16.0, (60, 2))
NAN = float("nan")
P_NAN = np.where(np.arange(120).reshape(60, 2) == 7, NAN, P)  # positions[3, 1] is NaN


@contextlib.contextmanager
def within(seconds):
    """Fail, rather than hang, a call that takes longer than ``seconds``."""
    def late(*_):
        raise TimeoutError(f"took more than {seconds} s")

    old = signal.signal(signal.SIGALRM, late)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


@pytest.mark.parametrize("args, kw, words", [
    ((P, 0.5), {}, r"^L = 0.5 is out of range: a finite number, 1 < L <= 1e\+12 \(the side"),
    ((P, 4.0), {}, "grid = 6 is out of range: 8 <= grid <= 4096"),
    ((P, 16.0), dict(grid=5000), "grid = 5000 is out of range"),
    ((np.zeros((0, 2)), 16.0), {}, "J >= 1 disks"),
    ((np.full((3, 2), NAN), 16.0), {}, r"^positions\[0, 0\] = nan is out of range"),
    ((P, NAN), {}, "L = nan"),
    ((np.zeros((0, 5, 2)), 16.0), {}, "^positions holds no snapshot"),
])
def test_power_spectrum_refuses_bad_input(args, kw, words):
    with pytest.raises(gs.ParameterError, match=words):
        power_spectrum(*args, **kw)


@pytest.mark.parametrize("kw, words", [
    (dict(L=10**400), r"^L = 1\S+ is out of range: a finite number, 1 < L <= 1e\+12"),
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


#: (positions, diameters, lo, hi) of sliding_images and the error each is.
BAD_IMAGES = [
    (P_NAN, None, 0.0, 16.0, r"^positions\[3, 1\] = nan is out of range: each a finite "
                             r"number \(disk centres, in d\)"),
    (np.zeros((5, 3)), None, 0.0, 16.0, r"^positions must have shape \(n, 2\), got \(5, 3\)"),
    (np.zeros(10), None, 0.0, 16.0, r"^positions must have shape \(n, 2\), got \(10,\)"),
    ([[1.0, "a"], [2.0, 3.0]], None, 0.0, 16.0, r"^positions must be an array of real "
                                                r"numbers \(each a finite number\), got"),
    ([[True, 0.5], [2.0, 3.0]], None, 0.0, 16.0, r"^positions must be an array of real numbers"),
    ([[1.0, 2.0], [3.0, 4.0]], [1.0, -1.0], 0.0, 16.0,
     r"^diameters\[1\] = -1.0 is out of range: each a finite number, 0 < x, x <= 16 "
     r"\(disk diameters"),
    ([[1.0, 2.0], [3.0, 4.0]], [0.0, 1.0], 0.0, 16.0, r"^diameters\[0\] = 0.0 is out of range"),
    ([[1.0, 2.0], [3.0, 4.0]], [1.0, NAN], 0.0, 16.0, r"^diameters\[1\] = nan is out of range"),
    ([[1.0, 2.0], [3.0, 4.0]], [True, 0.5], 0.0, 16.0, r"^diameters must be an array of real "
                                                       r"numbers \(each a finite number, 0 < x"),
    ([[1.0, 2.0], [3.0, 4.0]], ["1", "1"], 0.0, 16.0, r"^diameters must be an array of real"),
    ([[1.0, 2.0], [3.0, 4.0]], [1.0, 1e12], 0.0, 16.0,  # a reach of 1e12: the old hang
     r"^diameters\[1\] = 1000000000000.0 is out of range: .*x <= 16 \(disk diameters, in d, "
     r"none wider than the cell\)"),
    (P, None, 0.0, 1e12, r"^lo = 0.0, hi = 1000000000000.0: the window \[lo, hi\) must have 0 < "
                         r"hi - lo <= 10 L = 160 \(its width in d"),
    (P, None, -1e308, 1e308, r"^lo = -1e\+308, hi = 1e\+308: the window"),
    (P, None, 5.0, 5.0, r"^lo = 5.0, hi = 5.0: the window \[lo, hi\) must have 0 < hi - lo"),
    (P, None, 5.0, 1.0, r"^lo = 5.0, hi = 1.0: the window"),
]


@pytest.mark.parametrize("positions, diameters, lo, hi, words", BAD_IMAGES)
def test_sliding_images_refuses_a_bad_array_or_window_at_once(positions, diameters, lo, hi,
                                                             words):
    from granshear.plot.microstructure import sliding_images

    with within(5.0), pytest.raises(gs.ParameterError, match=words):
        sliding_images(positions, 16.0, 0.0, diameters, lo, hi)


def test_sliding_images_takes_the_widest_window_it_allows():
    from granshear.plot.microstructure import MAX_WINDOW_CELLS, sliding_images

    centres, *_ = sliding_images(P, 16.0, 3.0, None, 0.0, MAX_WINDOW_CELLS * 16.0)
    assert len(centres) >= MAX_WINDOW_CELLS**2 * len(P)


@pytest.mark.parametrize("kw, words", [
    (dict(positions=P_NAN), r"^positions\[3, 1\] = nan is out of range: each a finite number "
                            r"\(disk centres, in d\)"),
    (dict(positions=P[:, :1]), r"^positions must have shape \(n, 2\), got \(60, 1\)"),
    (dict(positions=[[True, 0.5]]), r"^positions must be an array of real numbers"),
    (dict(positions=[["1", "2"]]), r"^positions must be an array of real numbers"),
    (dict(values=np.where(np.arange(60) == 4, NAN, 1.0)),
     r"^values\[4\] = nan is out of range: each a finite number \(a number per disk"),
    (dict(values=[True] + [0.5] * 59), r"^values must be an array of real numbers"),
    (dict(values=["a"] * 60), r"^values must be an array of real numbers"),
    (dict(diameters=-np.ones(60)), r"^diameters\[0\] = -1.0 is out of range: each a finite "
                                   r"number, 0 < x, x <= 16"),
])
def test_snapshot_refuses_a_bad_array(kw, words):
    pytest.importorskip("matplotlib")
    from granshear.plot.microstructure import snapshot

    with pytest.raises(gs.ParameterError, match=words):
        snapshot(**{"positions": P, "L": 16.0, **kw})


@pytest.mark.parametrize("pos, vel, words", [
    (P_NAN, P, r"^positions\[3, 1\] = nan is out of range: each a finite number \(disk "
               r"centres"),
    (P, P_NAN, r"^velocities\[3, 1\] = nan is out of range: each a finite number \(lab-frame"),
    (P[:, :1], P, r"^positions must have shape \(n, 2\), got \(60, 1\)"),
    (P, P[:59], r"^velocities must have shape \(60, 2\), got \(59, 2\)"),
    (P, np.zeros((60, 3)), r"^velocities must have shape \(60, 2\), got \(60, 3\)"),
    ([[True, 0.5]], [[0.0, 0.0]], r"^positions must be an array of real numbers"),
    ([[1.0, 0.5]], [[False, 0.0]], r"^velocities must be an array of real numbers"),
    ([[1.0, 0.5]], [["0", 0.0]], r"^velocities must be an array of real numbers"),
    (np.zeros((0, 2)), np.zeros((0, 2)), r"^positions holds no disk: a snapshot needs J >= 1"),
])
def test_profile_snapshot_refuses_a_bad_array(pos, vel, words):
    pytest.importorskip("matplotlib")
    from granshear.plot.size import profile_snapshot

    with pytest.raises(gs.ParameterError, match=words):
        profile_snapshot(pos, vel, 16.0)


@pytest.mark.parametrize("diameters, words", [
    (-np.ones(60), r"^diameters\[0\] = -1.0 is out of range: each a finite number, 0 < x"),
    ([True] * 60, r"^diameters must be an array of real numbers"),
    (np.ones(60), r"^diameters has 60 disks, frame 1 has 59 positions"),
])
def test_animation_refuses_bad_diameters_before_writing(tmp_path, diameters, words):
    pytest.importorskip("matplotlib")
    from granshear.plot import animate

    frames = [dict(positions=P, offset=0.0, time=0.0), dict(positions=P[:59], offset=0.0,
                                                             time=1.0)]
    with pytest.raises(gs.ParameterError, match=words):
        animate(frames, tmp_path / "a.gif", L=16.0, diameters=diameters, dpi=20)
    assert not (tmp_path / "a.gif").exists()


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
        (lambda: snapshot(np.full((3, 2), NAN), 16.0), r"^positions\[0, 0\] = nan is out of "
                                                       r"range: each a finite number"),
        (lambda: profile_snapshot(P, P, 16.0, strips=-3), "strips = -3 is out of range"),
        (lambda: profile_snapshot(P, P, 16.0, strips=0), "strips = 0 is out of range"),
        (lambda: profile_snapshot(np.zeros((0, 2)), np.zeros((0, 2)), 16.0),
         r"^positions holds no disk: a snapshot needs J >= 1 disks"),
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
