"""Hopkins & Louge (1991), Table I, L/d = 21: the literature check.

The issue's criterion applies to the normal stresses (T11, T22 of each part): within 10% or
twice the combined uncertainty, whichever is larger. Shear stresses are held to 15% (the
nu = 0.1, e = 0.9 cell of 55 disks scatters most). CI runs every row with 6 seeds;
``pytest -m validate`` runs 16 seeds per row."""

import pytest

from granshear import validate


def check(seeds):
    rows = validate.validate(seeds=seeds)
    assert len(rows) == 36  # six scenes, six stresses each
    normal = [r for r in rows if "mT21" not in r["quantity"]]
    shear = [r for r in rows if "mT21" in r["quantity"]]
    bad = [r for r in normal if not r["agrees"]] + [r for r in shear if abs(r["rel_diff"]) > 0.15]
    assert not bad, validate.format_table(bad)
    assert all(r["steady"] for r in rows)
    return rows


def test_table1_small_cells_agree_with_the_paper():
    check(seeds=6)


@pytest.mark.validate
def test_table1_small_cells_agree_with_the_paper_sixteen_seeds():
    rows = check(seeds=16)
    # Beyond "agrees": the mean absolute deviation over all 36 values stays small.
    mean_dev = sum(abs(r["rel_diff"]) for r in rows) / len(rows)
    assert mean_dev < 0.05
