"""The command line covers the API: every scene option, strategy, contact law, sizes,
measurements, checkpoints and resume, trajectories, stores and the JSON and CSV output, each
parsed and run on a tiny scene and compared with the same run made through the API."""

import csv
import io
import json

import pytest

import granshear as gs
from granshear import cli
from granshear._jsontext import strict_json

pytestmark = pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")

SCENE = dict(nu=0.3, e=0.5, L=10.0, seed=1)
PROTOCOL = dict(collisions_per_disk=20, max_periods=2, threads=1)
TINY = ["run", "--nu", "0.3", "--e", "0.5", "--L", "10", "--collisions-per-disk", "20",
        "--max-periods", "2", "--threads", "1", "--no-progress"]


def run_json(capsys, argv):
    assert cli.main(argv + ["--format", "json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("options, kwargs", [
    (["--strategy", "event", "--tc", "1e-5"], dict(strategy="event", tc=1e-5)),
    (["--strategy", "soft", "--contact-time", "0.02", "--steps-per-contact", "20"],
     dict(strategy="soft", contact_time=0.02, steps_per_contact=20.0)),
    (["--tolerance", "0.02", "--overlap-rule", "first", "--dt-floor", "0.2"],
     dict(tolerance=0.02, overlap_rule="first", dt_floor=0.2)),
    (["--correction", "contact_time"], dict(correction="contact_time")),
    (["--gamma", "2"], dict(gamma=2.0)),
    (["--rough", "0.5", "0.3"], dict(contact=gs.Rough(e=0.5, mu=0.5, beta0=0.3))),
    (["--bidisperse", "1.4", "0.5"], dict(diameters=gs.Bidisperse(ratio=1.4, fraction=0.5))),
    (["--uniform-sizes", "1.5"], dict(diameters=gs.UniformSizes(max=1.5))),
    (["--measure", "profile", "collisions"], dict(measure=("stress", "profile", "collisions"))),
    (["--spectrum"], dict(measure=("stress", "spectrum"))),
    (["--seed", "4"], dict(seed=4)),
])
def test_each_run_option_is_the_api_s(capsys, options, kwargs):
    got = run_json(capsys, TINY + options)
    want = gs.simulate(**{**SCENE, **PROTOCOL, "progress": False, **kwargs}).to_dict()
    assert got == json.loads(strict_json(want)) | {"wall_time": got["wall_time"]}


def _refuse(constant):
    raise ValueError(f"{constant} is not JSON")


@pytest.mark.filterwarnings("ignore::granshear.NoSteadyStateWarning")
def test_json_output_is_strict_json_with_null_for_what_was_not_measured(capsys, tmp_path):
    """A run of two periods has no stress drift (NaN): null in JSON, which has no NaN."""
    assert cli.main(TINY + ["--format", "json", "--out", str(tmp_path / "r")]) == 0
    for text in (capsys.readouterr().out, (tmp_path / "r" / "result.json").read_text()):
        data = json.loads(text, parse_constant=_refuse)
        assert data["stress_drift_T11_relative"] is None
        assert isinstance(data["total_T11"], float)


def test_csv_output_is_one_row_with_a_header(capsys):
    assert cli.main(TINY + ["--format", "csv"]) == 0
    (row,) = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    want = gs.simulate(**SCENE, **PROTOCOL, progress=False).to_dict()
    assert float(row["total_T11"]) == want["total_T11"] and row["strategy"] == "overlap"


def test_checkpoint_and_resume(capsys, tmp_path):
    path = tmp_path / "run.gsc"
    ran = run_json(capsys, TINY + ["--checkpoint", str(path), "--checkpoint-every", "5"])
    assert path.exists()
    resumed = run_json(capsys, ["resume", str(path), "--threads", "1", "--no-progress",
                                "--checkpoint-every", "5", "--out", str(tmp_path / "r")])
    assert resumed == ran | {"wall_time": resumed["wall_time"]}
    assert json.loads((tmp_path / "r" / "result.json").read_text())["total_T11"] == \
        ran["total_T11"]
    assert cli.main(["resume", str(tmp_path / "none.gsc")]) == 2
    assert "no such checkpoint file" in capsys.readouterr().err


def test_trajectory_and_animation(capsys, tmp_path):
    pytest.importorskip("gsd")
    pytest.importorskip("matplotlib")
    from PIL import Image

    from granshear.trajectory import read_gsd

    gsd, gif = tmp_path / "t.gsd", tmp_path / "t.gif"
    assert cli.main(TINY + ["--trajectory", str(gsd), "--trajectory-every", "2",
                            "--animate", str(gif)]) == 0
    assert f"wrote {gif}" in capsys.readouterr().out
    frames = read_gsd(gsd)
    with Image.open(gif) as image:
        assert image.n_frames == len(frames) > 3


def test_sweep_takes_the_scene_options_and_prints_json_or_csv(capsys, tmp_path):
    grid = ["sweep", "--nu", "0.3", "--e", "0.5", "--L", "10", "--seeds", "2",
            "--collisions-per-disk", "20", "--max-periods", "2", "--workers", "1",
            "--no-progress", "--strategy", "event", "--rough", "0.5", "0.3",
            "--measure", "profile", "--threads", "1"]
    assert cli.main(grid + ["--format", "json", "--out", str(tmp_path / "s.json")]) == 0
    captured = capsys.readouterr()
    rows = json.loads(captured.out)
    assert "2 runs, 0 failed" in captured.err  # the count stays out of the JSON
    assert [r["seed"] for r in rows] == [1, 2] and {r["strategy"] for r in rows} == {"event"}
    assert all("band_u" in r and "spin_mean_spin" in r for r in rows)
    assert json.loads((tmp_path / "s.json").read_text()) == rows
    want = gs.simulate(**SCENE | dict(seed=2), **PROTOCOL, progress=False, strategy="event",
                       contact=gs.Rough(e=0.5, mu=0.5, beta0=0.3),
                       measure=("stress", "profile"))
    assert rows[1]["total_T11"] == want.stress.total[0, 0]
    assert cli.main(grid + ["--format", "csv"]) == 0
    table = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert [float(r["total_T11"]) for r in table] == [r["total_T11"] for r in rows]


def test_bad_combinations_are_refused_by_name(capsys):
    two_e = ["sweep", "--nu", "0.3", "--e", "0.5,0.7", "--L", "10", "--rough", "0.5", "0.3",
             "--no-progress"]
    assert cli.main(two_e) == 2
    assert "--rough: rough disks need one e" in capsys.readouterr().err
    assert cli.main(TINY + ["--strategy", "soft", "--rough", "0.5", "0.3"]) == 2
    assert "granshear: error:" in capsys.readouterr().err
    assert cli.main(TINY + ["--trajectory-every", "0", "--trajectory", "t.gsd"]) == 2
    assert "trajectory_every = 0.0 is out of range" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(TINY + ["--bidisperse", "1.4", "0.5", "--uniform-sizes", "1.5"])
    assert "not allowed with argument" in capsys.readouterr().err


@pytest.mark.parametrize("command", [["run"], ["resume"], ["sweep"], ["study", "size"]])
def test_help_has_an_example_of_every_option(capsys, command):
    with pytest.raises(SystemExit):
        cli.main(command + ["--help"])
    text = capsys.readouterr().out
    usage, examples = text.split("examples:")
    if command == ["run"]:
        parser = cli.build_parser()._subparsers._group_actions[0].choices["run"]
        options = [o for a in parser._actions for o in a.option_strings
                   if o.startswith("--") and o != "--help"]
        missing = [o for o in options if o not in examples]
        assert not missing, f"no example uses {missing}"
    assert "granshear " + command[0] in examples
