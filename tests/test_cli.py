"""The ``granshear`` command line: help, run, table1 (validate), sweep."""

import json
import subprocess
import sys

import pytest

import granshear as gs
from granshear import cli
from granshear._jsontext import strict_json

RUN = ["run", "--nu", "0.3", "--e", "0.5", "--L", "20.82", "--collisions-per-disk", "30",
       "--max-periods", "3", "--threads", "1", "--no-progress"]


@pytest.mark.parametrize("argv, words", [
    (["--help"], ["run", "table1", "sweep", "area fraction", "COMMAND --help"]),
    (["run", "--help"], ["--nu", "--tolerance", "--spectrum", "--out", "examples:", "83.27"]),
    (["table1", "--help"], ["--seeds", "--L-over-d", "examples:", "published values"]),
    (["validate", "--help"], ["--seeds", "examples:"]),
    (["sweep", "--help"], ["--scheduler", "comma-separated", "examples:", "granshear[dask]"]),
    (["advise", "--help"], ["--target", "--run", "examples:", "--accuracy"]),
])
def test_help_explains_each_command_with_examples(capsys, argv, words):
    with pytest.raises(SystemExit) as info:
        cli.main(argv)
    assert info.value.code == 0
    out = capsys.readouterr().out
    for w in words:
        assert w in out


def test_advise_prints_the_pick_and_runs_it(capsys):
    argv = ["advise", "--nu", "0.3", "--e", "0.5", "--L", "10.41", "--target", "0.08",
            "--seeds", "1", "--pilot-collisions-per-disk", "40", "--threads", "1", "--run"]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "pick:" in out and "every other ladder" in out and "standard error = s" in out
    assert "granshear: nu = 0.2971" in out  # the summary of the run that followed


def test_run_with_accuracy_takes_no_period_length(capsys):
    assert cli.main(["run", "--nu", "0.3", "--e", "0.5", "--L", "10.41", "--accuracy",
                     "0.05", "--collisions-per-disk", "100", "--no-progress"]) == 2
    assert "accuracy" in capsys.readouterr().err


def test_version_and_module_entry_point():
    out = subprocess.run([sys.executable, "-m", "granshear.cli", "--version"], check=True,
                         capture_output=True, text=True).stdout
    assert out.strip() == f"granshear {gs.__version__}"


@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")
def test_run_prints_the_summary_and_writes_result_json(capsys, tmp_path):
    assert cli.main(RUN + ["--out", str(tmp_path / "a")]) == 0
    out = capsys.readouterr().out
    assert "granshear: nu = 0.3008" in out and "collisional" in out and "total" in out
    data = json.loads((tmp_path / "a" / "result.json").read_text())
    ref = gs.simulate(nu=0.3, e=0.5, L=20.82, seed=1, collisions_per_disk=30, max_periods=3,
                      threads=1, progress=False).to_dict()
    assert data == json.loads(strict_json(ref)) | {"wall_time": data["wall_time"]}


def test_run_reports_a_bad_parameter(capsys):
    assert cli.main(["run", "--nu", "0.95", "--e", "0.5", "--L", "20.82"]) == 2
    assert "nu = 0.95 is out of range" in capsys.readouterr().err


def test_run_elastic_warns_and_says_not_steady(capsys):
    argv = ["run", "--nu", "0.3", "--e", "1", "--L", "20.82", "--collisions-per-disk", "20",
            "--max-periods", "2", "--no-progress"]
    assert cli.main(argv) == 0
    captured = capsys.readouterr()
    assert "granshear: warning:" in captured.err and "no steady state" in captured.err
    assert "NOT STEADY" in captured.out


class FakeResult:
    """A stand-in Result with the optional plotting methods."""

    def __init__(self):
        self.plotted = []

    def summary(self):
        return "fake summary"

    def to_dict(self):
        return {"nu": 0.3}

    def plot_snapshot(self, *, path):
        path.write_bytes(b"png")
        self.plotted.append(path.name)

    def plot_spectrum(self, *, path):
        path.write_bytes(b"png")
        self.plotted.append(path.name)


def test_run_spectrum_and_figures_when_simulate_supports_them(monkeypatch, tmp_path, capsys):
    fake, seen = FakeResult(), {}

    def simulate(*, measure=("stress",), **kwargs):
        seen.update(kwargs, measure=measure)
        return fake

    monkeypatch.setattr(cli, "simulate", simulate)
    assert cli.main(RUN + ["--spectrum", "--out", str(tmp_path)]) == 0
    assert seen["measure"] == ("stress", "spectrum") and seen["nu"] == 0.3
    assert fake.plotted == ["snapshot.png", "spectrum.png"]
    assert (tmp_path / "snapshot.png").exists() and (tmp_path / "spectrum.png").exists()
    assert "fake summary" in capsys.readouterr().out


def test_run_without_matplotlib_still_writes_result_json(monkeypatch, tmp_path, capsys):
    class NoMatplotlib(FakeResult):
        def plot_snapshot(self, *, path):
            raise ImportError("No module named 'matplotlib'")

    monkeypatch.setattr(cli, "simulate", lambda **kwargs: NoMatplotlib())
    assert cli.main(RUN + ["--out", str(tmp_path)]) == 0
    assert (tmp_path / "result.json").exists() and not (tmp_path / "snapshot.png").exists()
    assert 'pip install "granshear[plot]"' in capsys.readouterr().err


def test_run_spectrum_writes_the_figures(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    assert cli.main(RUN + ["--spectrum", "--out", str(tmp_path)]) == 0
    for name in ("result.json", "snapshot.png", "spectrum.png"):
        assert (tmp_path / name).stat().st_size > 0
    data = json.loads((tmp_path / "result.json").read_text())
    assert data["spectrum_n_snapshots"] > 0
    assert "spectrum.png" in capsys.readouterr().out


@pytest.mark.parametrize("command", ["table1", "validate"])
def test_table1_prints_ours_beside_the_papers(capsys, command):
    argv = [command, "--seeds", "2", "--collisions-per-disk", "20", "--max-periods", "2",
            "--threads", "1"]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "Hopkins & Louge (1991), Table I, L/d = 21" in out
    assert "paper" in out and "of 36 values agree" in out
    assert out.count("kin_T11") == 6  # one per row of the table


def test_table1_names_the_cell_sizes_it_has(capsys):
    assert cli.main(["table1", "--L-over-d", "42"]) == 2
    assert "--L-over-d 42: the paper's table has rows at L/d = 21, 167" in \
        capsys.readouterr().err


def test_validate_module_takes_table1_s_options(capsys):
    from granshear.validate import main

    argv = ["--seeds", "1", "--collisions-per-disk", "20", "--max-periods", "2", "--threads",
            "1", "--L-over-d", "21"]
    assert main(argv) == 0
    assert "Table I, L/d = 21" in capsys.readouterr().out


def test_sweep_with_every_run_failed_exits_1(capsys):
    argv = ["sweep", "--nu", "0.95", "0.97", "--e", "0.5", "--L", "14", "--workers", "1",
            "--no-progress"]
    assert cli.main(argv) == 1
    assert "granshear: error: every run failed (2 of 2" in capsys.readouterr().err


def test_sweep_prints_the_table_and_writes_csv(capsys, tmp_path):
    pd = pytest.importorskip("pandas")
    csv = tmp_path / "out" / "sweep.csv"
    argv = ["sweep", "--nu", "0.3,0.95", "--e", "0.5", "--L", "20.82", "--seeds", "1",
            "--collisions-per-disk", "20", "--max-periods", "2", "--workers", "2",
            "--no-progress", "--out", str(csv)]
    assert cli.main(argv) == 0
    captured = capsys.readouterr()
    out = captured.out
    assert "2 runs, 1 failed" in out and "ParameterError: nu = 0.95" in out
    assert "granshear: note: 1 of 2 runs failed" in captured.err
    df = pd.read_csv(csv)
    assert len(df) == 2 and df["nu_requested"].tolist() == [0.3, 0.95]
    assert df["error"].isna().tolist() == [True, False]


def test_sweep_rejects_a_bad_list(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["sweep", "--nu", "0.3,abc", "--e", "0.5", "--L", "20"])
    assert info.value.code == 2
    assert "comma-separated list of numbers" in capsys.readouterr().err
