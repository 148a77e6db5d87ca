"""The replay protocol on a SUMO run scores alerts against SUMO's SSM device too (an independent reference)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from riskwarn_env.evaluation import evaluate
from riskwarn_env.evaluation.replay import RecordingReplayConfig
from riskwarn_env.recordings import load_recording, save_recording
from riskwarn_env.sumo import simulate
from riskwarn_env.sumo.ssm import read_ssm, ssm_conflicts
from riskwarn_env.validation import ConfigError

FAST = {"backend": "serial", "workers": 1, "figures": False, "egos": {"first": 4}}


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("sumo") / "run"
    config = {"scenario": "following", "model": "krauss", "vehicles": 8, "seconds": 60.0, "seed": 2}
    return simulate({**config, "params": {"tau": 0.5}}, out)  # short time gaps: SSM conflicts below 5 s


def test_alerts_are_scored_against_the_ssm_conflicts(run, tmp_path: Path) -> None:
    config = RecordingReplayConfig(recording=str(run.fcd_path), ttc_conflict_s=5.0, **FAST)
    assert config.ssm_path() == str(run.ssm_path)
    summary = evaluate(config, tmp_path / "replay").to_dict()
    expected = ssm_conflicts(read_ssm(run.ssm_path), ttc_s=5.0, pet_s=config.pet_conflict_s)
    ids = load_recording(run.fcd_path).metadata["sumo_ids"]
    total = 0
    for driver in summary["drivers"]:
        times = np.unique([e.time_s for e in expected.get(ids[str(driver["track_id"])], ())])
        assert driver["ssm_conflict_times_s"] == pytest.approx(times.tolist())
        total += len(times)
    assert summary["ssm"]["conflicts"] == total > 0
    for scores in summary["totals"].values():
        assert {"ssm_precision", "ssm_recall", "ssm_lead_time_s_median"} <= set(scores)
    assert "Against SUMO's SSM device" in (tmp_path / "replay" / "report.md").read_text()


def test_without_an_ssm_log_the_summary_has_no_ssm_keys(run, tmp_path: Path) -> None:
    summary = evaluate(RecordingReplayConfig(recording=str(run.fcd_path), ssm=None, **FAST), tmp_path / "r")
    written = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary.ssm is None and "ssm" not in written
    assert not [k for k in written["totals"]["baseline"] if k.startswith("ssm")]
    assert not [k for k in written["drivers"][0] if k.startswith("ssm")]


def test_bad_ssm_keys_are_refused(run, tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"ssm='nope\.xml' must be 'auto', None or an existing file"):
        RecordingReplayConfig(recording=str(run.fcd_path), ssm="nope.xml")
    own = tmp_path / "drive.csv"
    save_recording(load_recording(run.fcd_path), own)
    with pytest.raises(ConfigError, match="ssm is for SUMO FCD recordings"):
        RecordingReplayConfig(recording=str(own), ssm=str(run.ssm_path))
    assert RecordingReplayConfig(recording=str(own)).ssm_path() is None  # auto: not a SUMO recording


def test_the_cli_takes_ssm_none_or_a_file(run, tmp_path: Path, capsys) -> None:
    from riskwarn_env import cli

    base = ["replay", str(run.fcd_path), "--ego", "0", "--backend", "serial", "--no-figures", "--quiet"]
    assert cli.main([*base, "--ssm", "none", "--out", str(tmp_path / "a")]) == 0
    assert "ssm" not in json.loads((tmp_path / "a" / "summary.json").read_text())
    assert cli.main([*base, "--ssm", str(run.ssm_path), "--out", str(tmp_path / "b")]) == 0
    assert "SSM precision" in capsys.readouterr().out
    assert cli.main([*base, "--ssm", str(tmp_path / "missing.xml"), "--out", str(tmp_path / "c")]) == 2
    assert "must be 'auto', None or an existing file" in capsys.readouterr().err
