"""Hopkins & Louge (1991), Table I, L/d = 21: the literature check.

CI runs every row with 3 seeds; ``pytest -m validate`` runs 8 seeds per row."""

import pytest

from granshear import validate


def check(seeds):
    rows = validate.validate(seeds=seeds)
    assert len(rows) == 36  # six scenes, six stresses each
    bad = [r for r in rows if not r["agrees"]]
    assert not bad, validate.format_table(bad)
    assert all(r["steady"] for r in rows)
    return rows


def test_table1_small_cells_agree_with_the_paper():
    check(seeds=3)


@pytest.mark.validate
def test_table1_small_cells_agree_with_the_paper_eight_seeds():
    rows = check(seeds=8)
    # Beyond "agrees": the mean absolute deviation over all 36 values stays small.
    mean_dev = sum(abs(r["rel_diff"]) for r in rows) / len(rows)
    assert mean_dev < 0.05
