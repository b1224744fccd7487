"""The spectrum measured during a run (SPEC section 6): where snapshots fall, what it shows."""

import math

import numpy as np
import pytest
from helpers import core_sim

import granshear as gs


def test_spectrum_is_only_built_when_asked():
    r = gs.simulate(nu=0.3, e=0.5, L=20.82, seed=1, collisions_per_disk=30)
    assert r.spectrum is None
    with pytest.raises(ValueError, match="measured no spectrum"):
        r.plot_spectrum()
    sim = core_sim(nu=0.3, e=0.5, L=20.82)
    assert sim.take_spectrum() is None


def test_snapshots_fall_exactly_where_the_offset_is_zero():
    sim = core_sim(nu=0.3, e=0.5, L=20.82, seed=2,
                           spectrum_grid=32)
    sim.run_steps(4000)
    power, sigma2, n = sim.take_spectrum()
    b = sim.take_batch()
    # One snapshot per unit of strain, each at an instant the stepper landed on D = 0.
    assert n == math.floor(sim.time + 1e-9) == b.zero_offset_instants
    assert power.shape == (32, 32) and power[0, 0] < 1e-20 * power.max()
    # Parseval, averaged: (1 / (N a))^2 sum F^2 = sigma^2.
    a = 20.82 / 32
    assert power.sum() / (32 * a) ** 2 == pytest.approx(sigma2, rel=1e-12)


def test_simulated_spectrum_equals_the_spectrum_of_its_snapshots():
    """The core's accumulation equals power_spectrum over the same snapshots."""
    L = 20.82
    sim = core_sim(nu=0.3, e=0.2, L=L, seed=3,
                           spectrum_grid=32)
    frames = []
    while len(frames) < 5:
        sim.run_steps(1)
        if sim.offset == 0.0:
            frames.append(sim.positions())
    power, sigma2, n = sim.take_spectrum()
    ref = gs.power_spectrum(np.array(frames), L, grid=32)
    assert n == 5
    np.testing.assert_allclose(np.fft.fftshift(power / n), ref.power, rtol=1e-10, atol=1e-14)


@pytest.fixture(scope="module")
def inelastic_pair():
    kw = dict(nu=0.1, L=83.27, collisions_per_disk=150, max_periods=3,
              measure=("stress", "spectrum"))
    return gs.simulate(e=0.2, seed=1, **kw), gs.simulate(e=0.9, seed=1, **kw)


def test_low_e_gives_a_stronger_microstructure(inelastic_pair):
    low, high = inelastic_pair
    m_low, m_high = low.spectrum.metrics, high.spectrum.metrics
    assert m_low["F2max"] > 1.4 * m_high["F2max"]
    assert m_low["PF025"] > m_high["PF025"]
    assert 0 < m_low["alpha_deg"] < 90  # bands tilted up from the flow direction


def test_result_carries_spectrum_metrics(inelastic_pair):
    low, _ = inelastic_pair
    d = low.to_dict()
    for key in ("lambda_d", "alpha_deg", "F2max", "A025", "PF025"):
        assert d[f"spectrum_{key}"] == low.spectrum.metrics[key]
    assert low.spectrum.n_snapshots >= 10


def test_spectrum_survives_checkpoint_and_resume(tmp_path):
    path = tmp_path / "s.gsc"
    kw = dict(nu=0.1, e=0.3, L=41.63, seed=2, collisions_per_disk=60, max_periods=3,
              measure=(gs.SpectrumMeasure(grid=64, exact=True), "stress"))
    a = gs.simulate(**kw)
    b = gs.simulate(**kw, checkpoint=path)
    c = gs.resume(path)
    for r in (b, c):
        assert np.array_equal(r.spectrum.power, a.spectrum.power)
        assert r.spectrum.metrics == a.spectrum.metrics


def test_bad_measure_is_refused():
    with pytest.raises(gs.ParameterError, match="measure"):
        gs.simulate(nu=0.3, e=0.5, L=20.82, measure=("stress", "rdf"))
    with pytest.raises(gs.ParameterError, match="^grid = 4 "):
        gs.simulate(nu=0.3, e=0.5, L=20.82, measure=(gs.SpectrumMeasure(grid=4),))


def test_pictures(tmp_path, inelastic_pair):
    pytest.importorskip("matplotlib")
    low, _ = inelastic_pair
    for fig, name in ((low.plot_snapshot(path=tmp_path / "snap.png"), "snap.png"),
                      (low.plot_spectrum(path=tmp_path / "spec.png"), "spec.png")):
        assert fig is not None and (tmp_path / name).stat().st_size > 10_000


@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")
def test_the_final_state_is_drawn_at_the_final_offset(monkeypatch):
    """The run ends at some offset D = gamma L t (mod L); its images across the top and the
    bottom are drawn shifted by it."""
    pytest.importorskip("matplotlib")
    import granshear.plot.microstructure as micro

    r = gs.simulate(nu=0.3, e=0.5, L=16.0, seed=1, collisions_per_disk=30, max_periods=2,
                    gamma=2.0, progress=False)
    t = sum(p.duration for p in r.periods)
    assert abs(math.remainder(r.offset - 2.0 * 16.0 * t, 16.0)) < 1e-9 * 16.0 * t
    assert abs(math.remainder(r.offset, 16.0)) > 0.1  # a test of something
    drawn = []
    monkeypatch.setattr(micro, "snapshot", lambda *a, **kw: drawn.append(kw["offset"]))
    r.plot_snapshot()
    assert drawn == [r.offset]


def test_measuring_the_spectrum_does_not_change_the_flow():
    kw = dict(nu=0.3, e=0.5, L=20.82, seed=5, collisions_per_disk=40)
    a = gs.simulate(**kw)
    b = gs.simulate(**kw, measure=("stress", "spectrum"))
    assert np.array_equal(a.stress.total, b.stress.total)
    assert np.array_equal(a.positions, b.positions)


@pytest.mark.parametrize("n, words", [("64", r"^n = '64' must be an integer, 1 <= n"),
                                      (64.0, r"^n = 64.0 must be an integer"),
                                      (True, r"^n = True must be an integer"),
                                      (0, r"^n = 0 is out of range: 1 <= n")])
def test_fft_friendly_names_a_bad_count(n, words):
    from granshear.measure import fft_friendly

    with pytest.raises(gs.ParameterError, match=words):
        fft_friendly(n)


def test_default_grids_are_fft_friendly_and_nearest():
    from granshear.measure import fft_friendly

    def factors_at_most_5(m):
        for p in (2, 3, 5):
            while m % p == 0:
                m //= p
        return m == 1

    smooth = [m for m in range(1, 9000) if factors_at_most_5(m)]
    for n in range(1, 4200):
        m = fft_friendly(n)
        assert factors_at_most_5(m)
        assert abs(m - n) == min(abs(s - n) for s in smooth), n
    # The paper's grids stay as they were, and no cell is more than 2% off a = 0.65 d.
    sizes = (20.82, 41.63, 83.27, 166.53, 333.0, 666.0, 1000.0, 2000.0)
    grids = [gs.SpectrumMeasure().resolved_grid(L) for L in sizes]
    assert grids[:4] == [32, 64, 128, 256] and grids[-1] == 3072
    for L, g in zip(sizes, grids, strict=True):
        assert abs(L / g / (0.92 / 2**0.5) - 1) < 0.02
