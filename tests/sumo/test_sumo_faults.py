"""Faults a hostile-user probe found in riskwarn sumo, each a row: refused with a clear error, or right."""

from __future__ import annotations

import gzip
import json
import re
import threading
from pathlib import Path

import pytest

from riskwarn_env import cli
from riskwarn_env.evaluation.replay import RecordingReplayConfig
from riskwarn_env.evaluation.replay.run import preflight
from riskwarn_env.recordings import load_recording
from riskwarn_env.sumo import SumoConfig, simulate
from riskwarn_env.sumo import simulation as simulation_module
from riskwarn_env.validation import ConfigError

SMALL = {"vehicles": 6, "seconds": 10.0}


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"step_s": 0.3, "seconds": 10.0}, "whole number .* of steps"),
        ({"seconds": 10.05}, "whole number .* of steps"),
        ({"step_s": 0.0125, "seconds": 5.0}, "whole number of milliseconds"),
        ({"step_s": 1.0, "seconds": 1.0}, r"at least 2\) of steps"),
        ({"params": {"maxvehpreview": 2.7}}, "must be one whole number"),
        ({"params": {"vehdynamics": [0, 1]}}, "must be one whole number"),
        ({"params": {"decel": 15.0}}, "decel must be <= emergencyDecel"),
        ({"params": {"decel": [4.0, 9.5]}}, "decel must be <= emergencyDecel"),
    ],
)
def test_configs_sumo_would_change_silently_are_refused(changes: dict, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        SumoConfig.from_dict(changes)


@pytest.mark.parametrize("seed", range(4))
def test_following_with_two_vehicles_runs(seed: int, tmp_path: Path) -> None:
    run = simulate({"scenario": "following", "vehicles": 2, "seconds": 2.0, "seed": seed}, tmp_path / "r")
    assert run.summary["vehicles_departed"] == 2


def test_ring_brakes_are_as_hard_as_asked(tmp_path: Path) -> None:
    run = simulate({"scenario": "stop-and-go", "model": "krauss", "vehicles": 20, "seconds": 60.0}, tmp_path / "r")
    brakes = [e for e in json.loads((run.out / "events.json").read_text()) if e["kind"] == "brake" and e["vehicle"]]
    fcd = run.fcd_path.read_text()
    assert brakes
    for brake in brakes:
        step = re.search(rf'<timestep time="{brake["time_s"] + 0.1:.2f}">(.*?)</timestep>', fcd, re.S).group(1)
        got = float(re.search(rf'<vehicle id="{brake["vehicle"]}"[^>]*acceleration="([-0-9.]+)"', step).group(1))
        assert got == pytest.approx(brake["acceleration_mps2"], abs=0.02)


def test_an_interrupt_while_publishing_takes_the_files_back(monkeypatch, tmp_path: Path) -> None:
    real = simulation_module.write_json

    def fail_on_summary(path, obj):
        if Path(path).name == "summary.json":
            raise KeyboardInterrupt
        return real(path, obj)

    monkeypatch.setattr(simulation_module, "write_json", fail_on_summary)
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        simulate({"scenario": "crossing", **SMALL}, out)
    assert [p.name for p in out.iterdir()] == [".lock"]
    monkeypatch.setattr(simulation_module, "write_json", real)
    assert simulate({"scenario": "crossing", **SMALL}, out).summary["steps"] == 100  # rerunning is safe


def test_a_run_with_files_missing_is_not_reused(tmp_path: Path) -> None:
    out = tmp_path / "run"
    simulate({"scenario": "crossing", **SMALL}, out)
    (out / "fcd.xml").unlink()
    with pytest.raises(ConfigError, match=r"files missing \(\['fcd.xml'\]\)"):
        simulate({"scenario": "crossing", **SMALL}, out)


def test_an_out_inside_another_run_is_refused(tmp_path: Path) -> None:
    simulate({"scenario": "crossing", **SMALL}, tmp_path / "run")
    with pytest.raises(ConfigError, match="is inside the SUMO run"):
        simulate({"scenario": "crossing", **SMALL}, tmp_path / "run" / "inner")
    assert not (tmp_path / "run" / "inner").exists() or not list((tmp_path / "run" / "inner").iterdir())


def test_one_simulation_per_process(tmp_path: Path) -> None:
    started, results = threading.Event(), {}

    def hold(ts, time_s):
        started.set()
        if time_s < 0.05:
            threading.Event().wait(1.0)

    def first():
        results["first"] = simulate({"scenario": "crossing", **SMALL}, tmp_path / "a", hook=hold)

    thread = threading.Thread(target=first)
    thread.start()
    started.wait(30)
    with pytest.raises(ConfigError, match="already running in this process"):
        simulate({"scenario": "crossing", **SMALL}, tmp_path / "b")
    thread.join()
    assert results["first"].summary["steps"] == 100 and not (tmp_path / "b").exists()


def test_cli_refuses_what_it_would_ignore(tmp_path: Path, capsys) -> None:
    out = str(tmp_path / "x")
    for args, message in (
        (["--equipped", "9"], "--equipped is for the co-simulation"),
        (["--model", "krauss", "--param", "tau=1", "--param", "tau=2"], "given twice"),
        (["--model", "krauss", "--sigma", "0.1", "--param", "sigma=0.9"], "given twice"),
    ):
        assert cli.main(["sumo", "stop-and-go", *args, "--out", out]) == 2
        assert message in capsys.readouterr().err
    assert not Path(out).exists()


def test_a_gzipped_fcd_and_another_runs_ssm_log_are_named(tmp_path: Path) -> None:
    run = simulate({"scenario": "crossing", **SMALL}, tmp_path / "a")
    other = simulate({"scenario": "stop-and-go", "vehicles": 12, "seconds": 10.0}, tmp_path / "b")
    packed = tmp_path / "fcd.xml.gz"
    packed.write_bytes(gzip.compress(run.fcd_path.read_bytes()))
    with pytest.raises(ConfigError, match="gzip-compressed; gunzip it first"):
        load_recording(packed)
    assert load_recording(run.fcd_path)
    config = RecordingReplayConfig(recording=str(run.fcd_path), ssm=str(other.ssm_path))
    with pytest.raises(ConfigError, match="does not belong to the recording"):
        preflight(config)


def test_the_crosscheck_command_is_one_line_on_bad_input(tmp_path: Path, capsys) -> None:
    from riskwarn_env.sumo.crosscheck import main

    assert main([str(tmp_path / "nothing")]) == 2
    assert main([str(tmp_path / "nothing"), "--model", "w99"]) == 2
    assert main([str(tmp_path / "nothing"), "--pairs", "/proc/no/such/pairs.csv"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 3 and all(line.startswith("error: ") for line in err)
    assert "only make a run with --scenario" in err[1] and "--pairs" in err[2]
