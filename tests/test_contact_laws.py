"""Contact laws as types: smooth (the default) and rough disks, through the public API."""

import numpy as np
import pytest

import granshear as gs


def test_e_alone_is_smooth_and_equals_the_explicit_law():
    a = gs.simulate(nu=0.3, e=0.7, L=20.82, seed=2, collisions_per_disk=30)
    b = gs.simulate(nu=0.3, L=20.82, seed=2, collisions_per_disk=30, contact=gs.Smooth(0.7))
    assert a.scene.contact == gs.Smooth(0.7) and a.spin is None
    assert np.array_equal(a.positions, b.positions)


@pytest.mark.parametrize("mu, beta0", [(0.0, 0.4), (0.5, -1.0)])
def test_frictionless_rough_disks_reproduce_the_smooth_run(mu, beta0):
    kw = dict(nu=0.3, L=20.82, seed=3, collisions_per_disk=40)
    smooth = gs.simulate(e=0.8, **kw)
    rough = gs.simulate(contact=gs.Rough(0.8, mu, beta0), **kw)
    assert np.array_equal(smooth.positions, rough.positions)
    # The same impulses; the stress sums are formed in another order (rounding only).
    np.testing.assert_allclose(smooth.stress.total, rough.stress.total, rtol=1e-12)


def test_rough_disks_spin_with_the_flow_and_share_energy():
    r = gs.simulate(nu=0.3, L=20.82, seed=1, contact=gs.Rough(0.9, 0.5, 0.4),
                    collisions_per_disk=200)
    # In simple shear the mean spin is the mean flow's rotation, -gamma / 2.
    assert r.spin["mean_spin"] == pytest.approx(-0.5, abs=0.02)
    assert 0.05 < r.spin["spin_temperature_ratio"] < 1.5
    # Friction dissipates: a rough flow is colder than the smooth one at the same e.
    smooth = gs.simulate(nu=0.3, e=0.9, L=20.82, seed=1, collisions_per_disk=200)
    assert r.temperature < smooth.temperature
    assert "spin temperature" in r.summary()
    assert r.to_dict()["spin_mean_spin"] == r.spin["mean_spin"]


def test_rough_run_resumes_bit_for_bit(tmp_path):
    kw = dict(nu=0.3, L=20.82, seed=1, contact=gs.Rough(0.9, 0.5, 0.4), collisions_per_disk=40)
    a = gs.simulate(**kw, checkpoint=tmp_path / "r.gsc")
    b = gs.resume(tmp_path / "r.gsc")
    assert np.array_equal(a.stress.total, b.stress.total) and a.spin == b.spin


@pytest.mark.parametrize("law, name, bounds", [(gs.Rough(0.9, -0.1, 0.4), "mu", "0 <= mu <= 1e6"),
                                               (gs.Rough(0.9, 1e9, 0.4), "mu", "0 <= mu <= 1e6"),
                                               (gs.Rough(0.9, 0.5, 1.2), "beta0", "-1 <= beta0"),
                                               (gs.Rough(1.2, 0.5, 0.4), "e", "0 <= e <= 1")])
def test_bad_rough_parameters_name_themselves(law, name, bounds):
    with pytest.raises(gs.ParameterError, match=rf"^{name} = .*{bounds}"):
        gs.Scene(nu=0.3, L=20.82, contact=law)


def test_contradicting_e_and_law_is_refused():
    with pytest.raises(ValueError, match="contradicts"):
        gs.Scene(nu=0.3, e=0.5, L=20.82, contact=gs.Rough(0.9, 0.5, 0.4))
    with pytest.raises(ValueError, match="overlap"):
        gs.Scene(nu=0.3, L=20.82, contact=gs.Rough(0.9, 0.5, 0.4), strategy="soft")
