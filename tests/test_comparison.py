"""Result.theory(): the applicable kinetic theory beside the simulation."""

import numpy as np
import pytest

import granshear as gs
from granshear import theory


@pytest.fixture(scope="module")
def dilute_run():
    return gs.simulate(nu=0.1, e=0.5, L=20.82, seed=1, collisions_per_disk=300)


def test_dilute_run_compares_with_dilute_and_full_theory(dilute_run):
    cmp = dilute_run.theory()
    names = {(r["theory"], r["part"]) for r in cmp.rows}
    assert names == {("dilute", "kinetic"), ("full", "kinetic"), ("full", "collisional"),
                     ("full", "total")}
    pred = theory.dilute(e=0.5, nu=dilute_run.nu).stress
    row = next(r for r in cmp.rows if r["theory"] == "dilute" and r["component"] == "T22")
    assert row["predicted"] == pytest.approx(pred[1, 1])
    assert row["simulated"] == dilute_run.stress.kinetic[1, 1]
    assert row["rel_diff"] == pytest.approx(row["simulated"] / row["predicted"] - 1)
    # Hopkins & Louge: the dilute theory describes small dilute cells (within ~15% here).
    dil = [r for r in cmp.rows if r["theory"] == "dilute"]
    assert all(abs(r["rel_diff"]) < 0.15 for r in dil), cmp.table()
    assert "dilute" in cmp.table()


def test_dense_run_uses_the_dense_limit():
    runs = [gs.simulate(nu=0.6, e=0.9, L=20.82, seed=s, collisions_per_disk=200)
            for s in (1, 2, 3)]
    cmps = [r.theory() for r in runs]
    dense = [[x for x in c.rows if x["theory"] == "dense"] for c in cmps]
    assert all(len(d) == 3 for d in dense)
    assert not any(x["theory"] == "dilute" for c in cmps for x in c.rows)
    # At e = 0.9 the dense theory is within ~25% of the collisional stresses (HL91, Table I:
    # +23% for -T21); one 300-disk cell scatters by ~5%, so the mean over three seeds is taken.
    mean_diff = np.mean([[x["rel_diff"] for x in d] for d in dense], axis=0)
    assert (np.abs(mean_diff) < 0.3).all(), [c.table() for c in cmps]
    assert np.isfinite([x["predicted"] for c in cmps for x in c.rows]).all()


@pytest.mark.parametrize("kw, words", [
    (dict(contact=gs.Rough(0.5, 0.5, 0.0)), "rough disks"),
    (dict(e=0.5, diameters=gs.Bidisperse(1.4)), "several sizes"),
    (dict(contact=gs.Smooth(0.5, v0=0.5)), "below v0"),
])
@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")  # two short periods
def test_a_run_the_theory_does_not_describe_gets_a_caveat(kw, words):
    r = gs.simulate(nu=0.3, L=14.0, seed=1, collisions_per_disk=30, max_periods=2,
                    progress=False, **kw)
    with pytest.warns(UserWarning, match=words):
        c = r.theory()
    assert words in c.caveat and c.table().startswith("note: ")


def test_smooth_equal_disks_get_no_caveat(dilute_run):
    assert dilute_run.theory().caveat is None


@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")  # e = 1 heats for ever
def test_an_elastic_run_has_no_theory_to_compare_with():
    r = gs.simulate(nu=0.3, e=1.0, L=14.0, seed=1, strategy="event", collisions_per_disk=10,
                    max_periods=2, progress=False)
    with pytest.raises(gs.ParameterError, match=r"^e = 1 has no steady state"):
        r.theory()
