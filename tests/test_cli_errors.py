"""Mistakes refused before anything runs, with a one-line error naming the option (exit 2):
paths that cannot be written, --animate without frames, bad sweep input; and the module entry
points (``python -m granshear``, ``python -m granshear.validate``)."""

import importlib
import subprocess
import sys

import numpy as np
import pytest

import granshear as gs
from granshear import cli, validate
from granshear.checkpoint import check_writable, write_checkpoint

TINY = ["run", "--nu", "0.3", "--e", "0.5", "--L", "14", "--collisions-per-disk", "30",
        "--max-periods", "2", "--threads", "1", "--no-progress"]


@pytest.fixture
def no_run(monkeypatch):
    """Fail the test if a simulation starts."""
    def refuse(*args, **kwargs):
        raise AssertionError("a run started before the input was checked")

    monkeypatch.setattr(cli, "simulate", refuse)
    monkeypatch.setattr(cli, "resume", refuse)
    monkeypatch.setattr(importlib.import_module("granshear.sweep"), "sweep", refuse)


def one_error(capsys, argv, *words):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granshear: error: "), err
    for w in words:
        assert w in lines[0]
    assert "Traceback" not in err


def test_python_m_granshear_is_the_command():
    out = subprocess.run([sys.executable, "-m", "granshear", "--help"], check=True,
                         capture_output=True, text=True).stdout
    assert out.startswith("usage: granshear ") and "table1" in out and "sweep" in out


def test_python_m_granshear_validate_is_table1(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["table1", "--help"])
    assert info.value.code == 0
    table1 = capsys.readouterr().out
    with pytest.raises(SystemExit) as info:
        validate.main(["--help"])
    assert info.value.code == 0
    assert capsys.readouterr().out == table1
    assert "--L-over-d" in table1 and "--max-periods" in table1
    assert "python -m granshear.validate" in table1
    assert validate.main(["--L-over-d", "42"]) == 2
    assert "--L-over-d 42: the paper's table has rows at L/d = 21, 167" in \
        capsys.readouterr().err
    with pytest.raises(gs.ParameterError, match="L_over_d = 42"):
        validate.validate(L_over_d=42)
    with pytest.raises(gs.ParameterError, match="seeds = 0"):
        validate.validate(seeds=0)
    # A numpy integer is an integer: its range is what is wrong.
    with pytest.raises(gs.ParameterError, match=r"^seeds = 0 is out of range: 1 <= seeds"):
        validate.validate(seeds=np.int64(0))
    with pytest.raises(gs.ParameterError, match=r"^seeds = '2' must be an integer"):
        validate.validate(seeds="2")


@pytest.mark.parametrize("option, path, words", [
    ("--checkpoint", "{tmp}/missing/x.gsc", ["--checkpoint", "does not exist"]),
    ("--checkpoint", "{tmp}", ["--checkpoint", "is a folder"]),
    ("--checkpoint", "/proc/x.gsc", ["--checkpoint", "takes no new files"]),
    ("--trajectory", "{tmp}/missing/t.gsd", ["--trajectory", "does not exist"]),
    ("--trajectory", "{tmp}", ["--trajectory", "is a folder"]),
    ("--out", "/proc/forbidden", ["--out /proc/forbidden", "cannot be made"]),
    ("--out", "{tmp}/file", ["--out", "is a file, not a folder"]),
])
def test_a_path_that_cannot_be_written_is_refused_before_the_run(capsys, tmp_path, no_run,
                                                                 option, path, words):
    (tmp_path / "file").write_text("")
    one_error(capsys, TINY + [option, path.format(tmp=tmp_path)], *words)


def test_animate_without_frames_is_refused_before_the_run(capsys, tmp_path, no_run):
    gif = str(tmp_path / "x.gif")
    one_error(capsys, TINY + ["--animate", gif], "--animate", "--trajectory FILE",
              "--measure snapshots")
    one_error(capsys, TINY + ["--measure", "snapshots", "--animate", str(tmp_path / "x.png")],
              "--animate", ".gif")
    one_error(capsys, TINY + ["--measure", "snapshots", "--animate", str(tmp_path / "no/x.gif")],
              "--animate", "does not exist")


def test_resume_animate_needs_a_run_with_frames(capsys, tmp_path):
    path = tmp_path / "run.gsc"
    assert cli.main(TINY + ["--checkpoint", str(path), "--format", "json"]) == 0
    capsys.readouterr()
    one_error(capsys, ["resume", str(path), "--animate", str(tmp_path / "x.gif")],
              "--animate", "keeps no frames")


def test_the_checkpoint_writer_names_the_user_s_path(tmp_path):
    for path in (tmp_path / "missing" / "x.gsc", tmp_path):
        with pytest.raises(gs.CheckpointError, match="cannot be written") as err:
            write_checkpoint(path, {}, b"")
        assert str(err.value).startswith(f"{path}: ") and ".tmp" not in str(err.value)
    assert list(tmp_path.iterdir()) == []  # no temporary file left behind


def test_check_writable_names_the_parameter(tmp_path):
    with pytest.raises(gs.ParameterError, match=r"^checkpoint = '.*missing/x.gsc': its folder"):
        check_writable("checkpoint", tmp_path / "missing" / "x.gsc")
    assert check_writable("--out", tmp_path / "a" / "b.csv", make_parents=True).name == "b.csv"
    assert (tmp_path / "a").is_dir() and list((tmp_path / "a").iterdir()) == []
    (tmp_path / "f").write_text("")
    with pytest.raises(gs.ParameterError, match="store = .*is a file, not a folder"):
        gs.sweep(nu=0.3, e=0.5, L=14.0, store=tmp_path / "f", progress=False)


def test_animation_progress_bar(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    import numpy as np

    from granshear.plot import animate

    frames = [dict(positions=np.array([[1.0, 1.0], [3.0, 2.5]]), offset=0.5 * k, time=0.1 * k)
              for k in range(4)]
    animate(frames, tmp_path / "quiet.gif", L=5.0, dpi=20)
    assert "frame" not in capsys.readouterr().err  # off unless asked for
    animate(frames, tmp_path / "a.gif", L=5.0, dpi=20, progress=True)
    err = capsys.readouterr().err  # the bar's last state depends on its refresh interval
    assert "granshear animate a.gif" in err and "/4 [" in err
    assert (tmp_path / "a.gif").stat().st_size > 0


def sweep_spy(monkeypatch, df=None):
    """Record the sweep's arguments and return ``df`` (default: one finished row)."""
    pd = pytest.importorskip("pandas")
    seen = {}

    def fake(**kwargs):
        seen.update(kwargs)
        return df if df is not None else pd.DataFrame(
            [dict(nu_requested=0.1, e=0.5, L=14.0, seed=1, error=None)])

    monkeypatch.setattr(importlib.import_module("granshear.sweep"), "sweep", fake)
    return seen


def test_sweep_lists_take_spaces_or_commas(monkeypatch, capsys):
    seen = sweep_spy(monkeypatch)
    assert cli.main(["sweep", "--nu", "0.1", "0.3", "--e", "0.5,0.7", "0.9", "--L", "14",
                     "--no-progress"]) == 0
    assert (seen["nu"], seen["e"], seen["L"]) == ([0.1, 0.3], [0.5, 0.7, 0.9], [14.0])


def test_sweep_exit_status_counts_the_failed_runs(monkeypatch, capsys):
    pd = pytest.importorskip("pandas")
    argv = ["sweep", "--nu", "0.95", "0.3", "--e", "0.5", "--L", "14", "--no-progress"]
    rows = [dict(nu_requested=0.95, e=0.5, L=14.0, seed=1, error="ParameterError: nu = 0.95"),
            dict(nu_requested=0.3, e=0.5, L=14.0, seed=1, error=None)]
    sweep_spy(monkeypatch, pd.DataFrame(rows))
    assert cli.main(argv) == 0
    assert "granshear: note: 1 of 2 runs failed" in capsys.readouterr().err
    sweep_spy(monkeypatch, pd.DataFrame([rows[0], dict(rows[0], nu_requested=0.97)]))
    assert cli.main(argv) == 1
    assert "granshear: error: every run failed (2 of 2" in capsys.readouterr().err


def test_sweep_bad_input_is_refused_before_the_runs(capsys, tmp_path):
    grid = ["sweep", "--nu", "0.3", "--e", "0.5", "--L", "14", "--no-progress"]
    one_error(capsys, grid + ["--workers", "0"], "--workers 0 is out of range")
    one_error(capsys, grid + ["--seeds", "1,1"], "seeds = [1, 1]", "more than once")
    one_error(capsys, grid + ["--measure", "snapshots"], "measure = 'snapshots'")
    one_error(capsys, grid + ["--out", "/proc/x/s.csv"], "--out /proc/x/s.csv")
    (tmp_path / "f").write_text("")
    one_error(capsys, grid + ["--store", str(tmp_path / "f" / "g")], "--store",
              "cannot be made")
    one_error(capsys, grid + ["--store", str(tmp_path / "f")], "--store",
              "is a file, not a folder")


def test_a_size_study_whose_runs_all_failed_says_why(capsys):
    argv = ["study", "size", "--nu", "0.3", "--e", "0.5", "--L", "3", "--seeds", "1",
            "--no-progress", "--no-spectrum", "--no-snapshot"]
    assert cli.main(argv) == 1
    err = capsys.readouterr().err
    assert "error: all 1 runs failed" in err and "L = 3 is out of range" in err


@pytest.mark.parametrize("options, fractions", [([], None), (["--no-soft"], ()),
                                                (["--contact-fractions", "0.04,0.02"],
                                                 [0.04, 0.02])])
def test_accuracy_passes_its_soft_ladder(monkeypatch, capsys, options, fractions):
    seen = {}
    monkeypatch.setattr(importlib.import_module("granshear.accuracy"), "accuracy_cost",
                        lambda **kwargs: seen.update(kwargs) or "the table")
    argv = ["accuracy", "--nu", "0.3", "--e", "0.5", "--L", "14"] + options
    assert cli.main(argv) == 0
    assert seen["contact_fractions"] == fractions and "the table" in capsys.readouterr().out


def test_accuracy_takes_no_soft_and_a_soft_ladder_together(capsys):
    with pytest.raises(SystemExit):
        cli.main(["accuracy", "--nu", "0.3", "--e", "0.5", "--L", "14", "--no-soft",
                  "--contact-fractions", "0.04"])
    assert "not allowed with" in capsys.readouterr().err
