"""granshear.size_study and `granshear study size`: a ladder of cell sizes through the sweep,
aggregated over seeds, with the onset of non-uniform shear, a report, CSV tables and figures."""

import math

import numpy as np
import pytest

import granshear as gs
from granshear import cli, study
from granshear.bands import BAND_THRESHOLD
from granshear.sweep import sweep

pd = pytest.importorskip("pandas")
# Tiny runs need not settle; what is tested here does not depend on it.
pytestmark = pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")

TINY = dict(collisions_per_disk=30, max_periods=3, max_workers=2, progress=False)


@pytest.fixture(scope="module")
def tiny():
    return gs.size_study(nu=0.3, e=0.5, L=[20.82, 10.41], seeds=2, seeds_large=1,
                         large_from=15.0, **TINY)


def test_one_row_per_run_with_fewer_seeds_for_the_large_cells(tiny):
    runs = tiny.runs
    assert [tuple(r) for r in runs[["L", "seed"]].itertuples(index=False)] == [
        (10.41, 1), (10.41, 2), (20.82, 1)]
    assert runs["error"].isna().all()
    for col in ("band_u", "band_ratio", "drifting", "profile_kinetic_T11", "spectrum_lambda_d",
                "spectrum_F2max", "not_uniform", "period1_band_u", "period1_kinetic_T11"):
        assert col in runs.columns, col
    assert "final_positions" not in runs.columns  # kept apart, in snapshots


def test_table_is_the_mean_and_standard_error_over_seeds(tiny):
    t, runs = tiny.table, tiny.runs
    assert t["L"].tolist() == [10.41, 20.82] and t["runs"].tolist() == [2, 1]
    small = runs[runs["L"] == 10.41]
    for q in ("total_T11", "kinetic_T11", "profile_kinetic_T11", "spectrum_lambda_d",
              "band_ratio"):
        v = small[q].to_numpy(dtype=float)
        assert t.loc[0, f"{q}_mean"] == pytest.approx(v.mean())
        assert t.loc[0, f"{q}_sem"] == pytest.approx(v.std(ddof=1) / math.sqrt(2))
        assert math.isnan(t.loc[1, f"{q}_sem"])  # one seed: no spread
    # The kinetic stress against the measured profile is below the one against the imposed.
    assert (t["profile_kinetic_T11_mean"] <= t["kinetic_T11_mean"]).all()


def test_history_has_every_period_of_every_run(tiny):
    h = tiny.history
    for _, r in tiny.runs.iterrows():
        rows = h[(h["L"] == r["L"]) & (h["seed"] == r["seed"])]
        assert rows["period"].tolist() == list(range(1, int(r["periods"]) + 1))
        last = rows.iloc[-1]
        assert last["band_u"] == pytest.approx(r["band_u"])
        assert last["kinetic_T11_imposed"] == pytest.approx(r["kinetic_T11"], rel=1e-9)


def test_snapshot_of_the_largest_cell(tiny):
    assert list(tiny.snapshots) == [(0.3, 0.5, 20.82, 1)]
    snap = tiny.snapshots[(0.3, 0.5, 20.82, 1)]
    n = int(tiny.runs.loc[2, "n_disks"])
    assert snap["positions"].shape == snap["velocities"].shape == (n, 2)
    # It is the run's own final state.
    r = gs.simulate(nu=0.3, e=0.5, L=20.82, seed=1, threads=1, collisions_per_disk=30,
                    max_periods=3, measure=("stress", "profile", "spectrum"), progress=False)
    np.testing.assert_array_equal(snap["positions"], r.positions)


def test_report_states_the_criterion_and_tabulates_every_size(tiny):
    text = tiny.report()
    assert text.startswith("# Size study")
    assert "## Criterion" in text and f"exceeds {BAND_THRESHOLD:g} times" in text
    assert "2 sqrt(<C_x^2>/J)/gamma" in text
    onset = tiny.onset.iloc[0]["L_onset"]
    assert (f"| 0.3 | 0.5 | {onset:g} |" if math.isfinite(onset)
            else "| 0.3 | 0.5 | none up to 20.82 |") in text
    for L in ("| 10.41 |", "| 20.82 |"):
        assert text.count(L) >= 3  # stresses, microstructure and the per-period table
    assert "kinetic T11 imposed" in text and "kinetic T11 measured" in text
    assert "(1 for L/d >= 15)" in text
    # Why a size is not uniform: its runs not steady (the drifting among them) and banded.
    assert "| not steady | drifting | band |" in text
    for r in tiny.table.itertuples():
        n = int(r.runs)
        assert f"| {int(r.not_steady)}/{n} | {int(r.drifting)}/{n} | {int(r.band)}/{n} |" in text


def test_save_writes_tables_report_and_figures(tiny, tmp_path):
    written = tiny.save(tmp_path / "s")
    names = {p.name for p in written}
    assert {"runs.csv", "table.csv", "history.csv", "onset.csv", "report.md", "stresses.png",
            "microstructure.png", "bands.png", "band_history.png",
            "snapshot_nu0.3_e0.5_L20.82_seed1.png"} <= names
    assert all(p.stat().st_size > 0 for p in written)
    back = pd.read_csv(tmp_path / "s" / "table.csv")
    np.testing.assert_allclose(back["total_T11_mean"], tiny.table["total_T11_mean"])
    assert "![stresses.png](stresses.png)" in (tmp_path / "s" / "report.md").read_text()
    back = gs.SizeStudy.load(tmp_path / "s")
    pd.testing.assert_frame_equal(back.table, tiny.table)
    both = gs.SizeStudy.combine_saved([tmp_path / "s", tmp_path / "missing"])
    assert len(both.runs) == len(tiny.runs)
    assert gs.SizeStudy.combine_saved([tmp_path / "missing"]) is None


def test_save_and_load_name_a_path_that_is_not_one(tiny, tmp_path):
    with pytest.raises(gs.ParameterError, match=r"^directory = 5 must be a path \(str or "):
        tiny.save(5)
    with pytest.raises(gs.ParameterError, match=r"^path = 5 must be a path"):
        tiny.plot_stresses(path=5)
    with pytest.raises(gs.ParameterError, match=r"^directory = None must be a path"):
        gs.SizeStudy.load(None)
    with pytest.raises(gs.ParameterError, match=r"^directories\[1\] = 5 must be a path"):
        gs.SizeStudy.combine_saved([tmp_path, 5])
    with pytest.raises(gs.ParameterError, match=r"^directories = 'runs': give a list"):
        gs.SizeStudy.combine_saved("runs")  # not the folders r, u, n and s


def _runs(flags):
    """A synthetic runs table: {L: [(steady, band), ...]} for nu = 0.1, e = 0.2."""
    rows = [dict(nu_requested=0.1, e=0.2, L=L, seed=k + 1, error=None, steady=s, band=b,
                 drifting=not s) for L, runs in flags.items() for k, (s, b) in enumerate(runs)]
    return study._flag(pd.DataFrame(rows))


def test_onset_is_the_smallest_size_where_half_the_runs_are_not_uniform():
    runs = _runs({20.0: [(True, False)] * 2, 40.0: [(False, False), (True, False),
                                                      (True, False)],
                  80.0: [(True, True), (False, False)], 160.0: [(False, True)] * 2})
    o = study._onset(runs).iloc[0]
    assert o["L_onset"] == 80.0  # one run of three at 40 is not half
    assert o["L_first_drifting"] == 40.0 and o["L_first_band"] == 80.0 and o["L_max"] == 160.0
    uniform = study._onset(_runs({20.0: [(True, False)], 40.0: [(True, False)]})).iloc[0]
    assert math.isnan(uniform["L_onset"])
    # A failed run is neither uniform nor not: it does not count.
    runs = _runs({20.0: [(True, False)], 40.0: [(True, False)]})
    runs.loc[1, "error"] = "SimulationError: boom"
    assert not runs.loc[1, "not_uniform"]
    assert study._onset(runs).iloc[0]["L_max"] == 20.0


def test_onset_holds_from_there_on_and_a_band_must_matter():
    # A lone not-uniform size below uniform ones is not the onset.
    runs = _runs({20.0: [(True, False)], 40.0: [(False, False)], 80.0: [(True, False)],
                  160.0: [(True, True)], 320.0: [(True, True)]})
    assert study._onset(runs).iloc[0]["L_onset"] == 160.0
    # Far above its random level, but carrying 0.5% of the kinetic T11 and 0.3% of nu: no band.
    rows = [dict(nu_requested=0.3, e=0.9, L=1000.0, seed=1, error=None, steady=True, nu=0.3,
                 band_ratio=40.0, profile_mean_flow_T11=mf, profile_kinetic_T11_imposed=1.0,
                 band_nu=0.001) for mf in (0.005, 0.03)]
    flagged = study._flag(pd.DataFrame(rows))
    assert list(flagged["band"]) == [False, True]
    assert flagged["band_share"].tolist() == pytest.approx([0.005, 0.03])


def test_a_folder_whose_pickle_is_no_study_is_named(tmp_path):
    import pickle

    (tmp_path / "study.pkl").write_bytes(pickle.dumps({"not": "a study"}))
    with pytest.raises(gs.ParameterError, match=r"^directory = .*: its study.pkl holds a dict, "
                                                r"not a SizeStudy"):
        gs.SizeStudy.load(tmp_path)


def test_arguments_are_checked():
    with pytest.raises(gs.KeywordError, match="spectrum=True/False"):
        gs.size_study(nu=0.3, e=0.5, L=[10.41], measure=("stress",))
    for bad in (math.nan, 10**400, True):
        with pytest.raises(gs.ParameterError, match="^large_from = "):
            gs.size_study(nu=0.3, e=0.5, L=[10.41], large_from=bad)
    with pytest.raises(gs.ParameterError, match=r"^store = 3 must be a path"):
        gs.size_study(nu=0.3, e=0.5, L=[10.41], store=3)
    with pytest.raises(gs.ParameterError, match=r"^seeds_large = 0 is out of range"):
        gs.size_study(nu=0.3, e=0.5, L=[10.41], seeds_large=0)
    with pytest.raises(gs.ParameterError,
                       match=r"^tolerence: not a keyword of size_study\(\) \(did you mean "
                             r"tolerance\?\).*seeds_large"):
        gs.size_study(nu=0.3, e=0.5, L=[10.41], tolerence=0.01)


def test_sweep_carries_the_band_columns_and_chosen_final_states():
    df = sweep(nu=0.3, e=0.5, L=[10.41, 20.82], seeds=1, measure=("stress", "profile"),
               keep_state=lambda nu, e, L, seed: L > 15, collisions_per_disk=20, max_periods=2,
               max_workers=2, progress=False)
    one = gs.simulate(nu=0.3, e=0.5, L=20.82, seed=1, threads=1, collisions_per_disk=20,
                      max_periods=2, measure=("stress", "profile"), progress=False)
    d = one.to_dict()
    for key in ("band_u_A1", "band_nu_A1", "band_ratio", "profile_kinetic_T11",
                "profile_kinetic_T11_imposed", "drifting", "period2_band_u"):
        assert df.loc[1, key] == d[key], key
    assert df.loc[0, "final_positions"] is None
    np.testing.assert_array_equal(df.loc[1, "final_positions"], one.positions)
    np.testing.assert_array_equal(df.loc[1, "final_velocities"], one.velocities)
    assert df.loc[1, "final_offset"] == one.offset and one.offset != 0.0
    plain = sweep(nu=0.3, e=0.5, L=10.41, collisions_per_disk=20, max_periods=2,
                  max_workers=1, progress=False)
    assert "final_positions" not in plain.columns and "band_u" not in plain.columns


def test_profile_snapshot_draws_the_strip_profile():
    from granshear.plot.size import profile_snapshot

    rng = np.random.default_rng(0)
    L = 30.0
    pos = rng.uniform(0, L, (400, 2))
    vel = np.column_stack([pos[:, 1] - L / 2 + 2 * np.sin(2 * np.pi * pos[:, 1] / L),
                           np.zeros(400)])
    fig = profile_snapshot(pos, vel, L, strips=10)
    side = fig.axes[1]
    x, y = side.lines[0].get_data()
    np.testing.assert_allclose(y, (np.arange(10) + 0.5) * 3.0)
    strip = (pos[:, 1] // 3).astype(int)
    du = 2 * np.sin(2 * np.pi * pos[:, 1] / L)
    np.testing.assert_allclose(x, [du[strip == j].mean() for j in range(10)])
    with pytest.raises(ValueError, match="shape"):
        profile_snapshot(pos, vel[:10], L)


def test_large_snapshots_show_the_cell_mean_field():
    from granshear.plot import size

    rng = np.random.default_rng(1)
    L, n = 400.0, size.FIELD_FROM_DISKS + 1
    pos = rng.uniform(0, L, (n, 2))
    band = 3 * np.sin(2 * np.pi * pos[:, 1] / L)
    vel = np.column_stack([pos[:, 1] - L / 2 + band, np.zeros(n)])
    image = size.profile_snapshot(pos, vel, L).axes[0].images[0].get_array()
    assert image.shape == (size.FIELD_CELLS, size.FIELD_CELLS)
    # Rows of cells in y carry the band: their means follow 3 sin(2 pi y / L).
    yc = (np.arange(size.FIELD_CELLS) + 0.5) * L / size.FIELD_CELLS
    np.testing.assert_allclose(np.nanmean(image, axis=1), 3 * np.sin(2 * np.pi * yc / L),
                               atol=0.05)


def test_cli_study_size_writes_its_files(capsys, tmp_path):
    out = tmp_path / "study"
    argv = ["study", "size", "--nu", "0.3", "--e", "0.5,0.9", "--L", "10.41", "20.82",
            "--seeds", "1", "--collisions-per-disk", "20", "--max-periods", "2",
            "--workers", "2", "--no-progress", "--no-spectrum", "--out", str(out)]
    assert cli.main(argv) == 0
    text = capsys.readouterr().out
    assert "# Size study" in text and "## nu = 0.3, e = 0.9" in text
    runs = pd.read_csv(out / "runs.csv")
    assert len(runs) == 4 and sorted(set(runs["e"])) == [0.5, 0.9]
    assert "spectrum_lambda_d" not in runs.columns
    for name in ("report.md", "table.csv", "history.csv", "onset.csv", "stresses.png",
                 "snapshot_nu0.3_e0.9_L20.82_seed1.png"):
        assert (out / name).is_file(), name


def test_cli_study_help_has_examples(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["study", "size", "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    for word in ("--seeds-large", "--large-from", "--scheduler", "--threads 2 --workers 1",
                 "examples:"):
        assert word in out


def test_size_study_on_a_dask_cluster_brings_back_the_snapshot():
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        s = gs.size_study(nu=0.3, e=0.5, L=[10.41], seeds=1, client=cluster.scheduler_address,
                          collisions_per_disk=20, max_periods=2, spectrum=False,
                          progress=False)
    assert s.runs["error"].isna().all() and len(s.runs) == 1
    snap = s.snapshots[(0.3, 0.5, 10.41, 1)]
    local = gs.simulate(nu=0.3, e=0.5, L=10.41, seed=1, threads=1, collisions_per_disk=20,
                        max_periods=2, measure=("stress", "profile"), progress=False)
    np.testing.assert_array_equal(snap["positions"], local.positions)
    assert s.runs.loc[0, "band_ratio"] == local.to_dict()["band_ratio"]
