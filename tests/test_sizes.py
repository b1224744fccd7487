"""Disks of two sizes through the public API."""

import math

import numpy as np
import pytest

import granshear as gs


def test_ratio_one_reproduces_the_equal_disk_run():
    kw = dict(nu=0.3, e=0.7, L=20.82, seed=1, collisions_per_disk=50)
    a = gs.simulate(**kw)
    b = gs.simulate(**kw, diameters=gs.Bidisperse(ratio=1.0, fraction=0.5))
    assert np.array_equal(a.positions, b.positions)
    np.testing.assert_allclose(b.stress.total, a.stress.total, rtol=1e-12)


def test_a_mixture_fills_its_real_area_and_conserves_momentum():
    s = gs.Scene(nu=0.5, e=0.7, L=41.63, seed=2, diameters=gs.Bidisperse(1.4, 0.3))
    sim = gs._core.Simulation(s.core_scene(), threads=1)
    d = sim.diameters()
    assert np.count_nonzero(d == 1.4) == round(0.3 * len(d))
    area = (math.pi / 4 * d**2).sum() / s.L**2
    assert area == pytest.approx(s.real_nu, rel=1e-12) and abs(s.real_nu - 0.5) < 0.005
    sim.run_steps(3000)
    p = np.array(sim.peculiar_momentum())
    assert np.all(np.abs(p) < 1e-10)


def test_mixture_result_carries_its_diameters(tmp_path):
    kw = dict(nu=0.4, e=0.6, L=20.82, seed=1, collisions_per_disk=40,
              diameters=gs.Bidisperse(1.4, 0.5))
    r = gs.simulate(**kw, checkpoint=tmp_path / "m.gsc")
    assert r.diameters is not None and r.diameters.shape == (r.n_disks,)
    assert r.steady and np.all(np.isfinite(r.stress.total)) and r.max_overlap < 0.1
    again = gs.resume(tmp_path / "m.gsc")
    assert np.array_equal(again.stress.total, r.stress.total)


@pytest.mark.parametrize("kw, name", [(dict(diameters=gs.Bidisperse(0.5, 0.5)), "ratio"),
                                      (dict(diameters=gs.Bidisperse(1.4, 1.5)), "fraction"),
                                      (dict(diameters=gs.UniformSizes(0.0)), "max"),
                                      (dict(diameters=gs.UniformSizes(0.5)), "max"),
                                      (dict(diameters=gs.UniformSizes(math.nan)), "max"),
                                      (dict(diameters=gs.UniformSizes(1e3)), "max")])
def test_bad_sizes_name_themselves(kw, name):
    with pytest.raises(gs.ParameterError, match=rf"^{name} = "):
        gs.Scene(nu=0.3, e=0.5, L=20.82, **kw)


@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")
def test_sizes_combine_with_the_spectrum_and_rough_disks():
    mix = gs.Bidisperse(1.4, 0.5)
    kw = dict(nu=0.3, L=20.82, diameters=mix, collisions_per_disk=20, max_periods=2)
    r = gs.simulate(e=0.5, measure=("stress", "spectrum"), **kw)
    assert r.spectrum is not None and np.all(np.isfinite(r.stress.total))
    r = gs.simulate(contact=gs.Rough(0.5, 0.5, 0.4), **kw)
    assert np.isfinite(r.spin["mean_spin"]) and np.all(np.isfinite(r.stress.total))


def test_the_field_of_a_mixture_holds_each_disk_area():
    from granshear._core import concentration_field

    rng = np.random.default_rng(3)
    side, n = 20.0, 32
    positions = rng.uniform(0, side, (150, 2))
    d = rng.uniform(0.5, 2.0, 150)
    for exact in (False, True):
        field = concentration_field(positions, side, n, exact=exact, diameters=d)
        assert field.mean() == pytest.approx((math.pi / 4 * d**2).sum() / side**2, rel=1e-13)
        ones = concentration_field(positions, side, n, exact=exact, diameters=np.ones(150))
        assert np.array_equal(ones, concentration_field(positions, side, n, exact=exact))
    with pytest.raises(gs.ParameterError, match="^diameters = "):
        concentration_field(positions, side, n, diameters=np.full(150, -1.0))
    with pytest.raises(ValueError, match="shape"):
        concentration_field(positions, side, n, diameters=np.ones(149))


def test_uniform_sizes_spread_evenly():
    s = gs.Scene(nu=0.4, e=0.7, L=30.0, seed=1, diameters=gs.UniformSizes(max=1.5))
    sim = gs._core.Simulation(s.core_scene(), threads=1)
    d = np.sort(sim.diameters())
    assert d.min() > 1.0 and d.max() < 1.5
    np.testing.assert_allclose(np.diff(d), 0.5 / len(d), rtol=1e-9)
    assert (math.pi / 4 * d**2).sum() / s.L**2 == pytest.approx(s.real_nu, rel=1e-12)
    r = gs.simulate(s, collisions_per_disk=40)
    assert np.all(np.isfinite(r.stress.total)) and r.max_overlap < 0.1
