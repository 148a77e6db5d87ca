"""riskwarn_env.sumo: configs, populations, scenarios and seeded SUMO runs into a safe --out."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from riskwarn_env import cli
from riskwarn_env.sumo import MODELS, SCENARIOS, SumoConfig, SumoMissing, draw_population, installation, simulate
from riskwarn_env.sumo.population import COMMON, DRIVERSTATE, LIMITS, POPULATIONS, parse_param
from riskwarn_env.validation import ConfigError

SMALL = {"vehicles": 8, "seconds": 30.0}


def body(path: Path) -> str:
    """A SUMO output without its 'generated on' date line."""
    return re.sub(r"generated on \S+", "", path.read_text(encoding="utf-8"))


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"scenario": "motorway"}, "scenario"),
        ({"model": "gipps"}, "model"),
        ({"vehicles": 1}, "vehicles"),
        ({"seconds": 0.5}, "seconds"),
        ({"step_s": 2.0}, "step_s"),
        ({"model": "eidm", "driverstate": True}, "driver state device acts on the models"),
        ({"params": {"sigma": 0.5}}, "parameter 'sigma' is not one of model 'eidm'"),
        ({"params": {"tau": 7.0}}, r"tau=7.0 is out of range"),
        ({"params": {"tau": [2.0, 1.0]}}, "low must be <= high"),
        ({"params": {"tau": [1.0, 2.0, 3.0]}}, "number or a \\[low, high\\] range"),
        ({"bogus": 1}, "bogus"),
    ],
)
def test_bad_configs_name_the_key(changes: dict, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        SumoConfig.from_dict(changes)


def test_param_parsing() -> None:
    assert parse_param("tau=1.5") == ("tau", 1.5)
    assert parse_param("tau=1:2") == ("tau", (1.0, 2.0))
    for bad in ("tau", "=1", "tau=x", "tau=1:2:3"):
        with pytest.raises(ConfigError, match="NAME=VALUE"):
            parse_param(bad)


def test_every_parameter_has_limits_and_defaults_inside_them() -> None:
    tables = [COMMON, DRIVERSTATE, *POPULATIONS.values()]
    for table in tables:
        for name, value in table.items():
            lo, hi = LIMITS[name]
            values = value if isinstance(value, tuple) else (value,)
            assert all(lo <= v <= hi for v in values), name
    assert set(POPULATIONS) == set(MODELS)


def test_population_draws_are_seeded_and_in_range() -> None:
    a = draw_population("eidm", 50, np.random.default_rng(3))
    b = draw_population("eidm", 50, np.random.default_rng(3))
    assert [d.attributes for d in a] == [d.attributes for d in b]
    taus = np.array([d.attributes["tau"] for d in a])
    assert taus.min() >= 0.8 and taus.max() <= 2.0 and taus.std() > 0.1
    xml = a[0].xml()
    for name in (*COMMON, *POPULATIONS["eidm"]):  # every parameter written explicitly
        assert f' {name}="' in xml
    state = draw_population("krauss", 3, np.random.default_rng(0), driverstate=True)[0].xml()
    assert 'key="has.driverstate.device" value="true"' in state
    assert all(f'key="device.driverstate.{name}"' in state for name in DRIVERSTATE)


@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_every_scenario_runs_and_writes_its_recording(scenario: str, tmp_path: Path) -> None:
    run = simulate({"scenario": scenario, "model": "krauss", **SMALL}, tmp_path / "run")
    for name in ("fcd.xml", "ssm.xml", "collisions.xml", "net.net.xml", "routes.rou.xml", "population.csv"):
        assert (run.out / name).is_file(), name
    summary = json.loads((run.out / "summary.json").read_text())
    assert summary["fingerprint"] == run.config.fingerprint
    assert summary["steps"] == 300 and summary["vehicles_departed"] >= 1
    assert summary["versions"]["eclipse-sumo"].startswith("1.28")
    assert not [p for p in run.out.iterdir() if p.name.startswith(".staging")]
    header = run.fcd_path.read_text(encoding="utf-8")[:3000]
    assert 'route-files value="routes.rou.xml"' in header  # relative: the reader finds the vTypes beside it


def test_same_seed_same_fcd_other_seed_other_fcd(tmp_path: Path) -> None:
    config = {"scenario": "following", "model": "eidm", **SMALL}
    a = simulate(config, tmp_path / "a")
    b = simulate(config, tmp_path / "b")
    c = simulate({**config, "seed": 1}, tmp_path / "c")
    for name in ("fcd.xml", "ssm.xml", "events.json", "routes.rou.xml"):
        assert body(a.out / name) == body(b.out / name), name
    assert body(a.fcd_path) != body(c.fcd_path)


def test_following_applies_its_hard_brakes(tmp_path: Path) -> None:
    run = simulate({"scenario": "following", "model": "idm", "vehicles": 12, "seconds": 60.0}, tmp_path / "r")
    events = json.loads((run.out / "events.json").read_text())
    brakes = [e for e in events if e["kind"] == "brake" and e["vehicle"]]
    assert brakes and run.summary["events"]["brake_applied"] == len(brakes)
    first = brakes[0]
    fcd = run.fcd_path.read_text(encoding="utf-8")
    step = re.search(rf'<timestep time="{first["time_s"] + 0.3:.2f}">(.*?)</timestep>', fcd, re.S).group(1)
    vehicle = re.search(rf'<vehicle id="{first["vehicle"]}"[^>]*acceleration="([-0-9.]+)"', step)
    assert float(vehicle.group(1)) == pytest.approx(first["acceleration_mps2"], abs=0.01)


def test_an_out_with_another_run_is_refused_and_kept(tmp_path: Path) -> None:
    out = tmp_path / "run"
    first = simulate({"scenario": "crossing", **SMALL}, out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    again = simulate({"scenario": "crossing", **SMALL}, out)
    assert again.reused and again.summary == first.summary
    with pytest.raises(ConfigError, match="holds a SUMO run of another config"):
        simulate({"scenario": "crossing", **SMALL, "seed": 5}, out)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    with pytest.raises(ConfigError, match="not empty and holds no SUMO run"):
        simulate({"scenario": "crossing", **SMALL}, foreign)
    assert [p.name for p in foreign.iterdir()] == ["notes.txt"]


def test_an_interrupted_run_leaves_out_as_it_was(tmp_path: Path) -> None:
    def interrupt(ts: object, time_s: float) -> None:
        if time_s >= 5.0:
            raise KeyboardInterrupt

    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        simulate({"scenario": "following", **SMALL}, out, hook=interrupt)
    assert [p.name for p in out.iterdir()] == [".lock"]  # the run's lock file, and nothing else
    assert simulate({"scenario": "following", **SMALL}, out).summary["steps"] == 300  # libsumo was closed


def test_missing_sumo_is_one_clear_line(monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys) -> None:
    def no_module(name: str) -> None:
        raise ImportError(name)

    monkeypatch.setattr(installation.importlib, "import_module", no_module)
    monkeypatch.setattr(installation.shutil, "which", lambda name: None)
    with pytest.raises(SumoMissing, match=r'pip install -e "\.\[sumo\]"'):
        simulate({"scenario": "following", **SMALL}, tmp_path / "run")
    assert not (tmp_path / "run").exists()
    assert cli.main(["sumo", "following", "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "SUMO is not installed" in err and "[sumo]" in err


def test_cli_runs_and_reports(tmp_path: Path, capsys) -> None:
    out = tmp_path / "cli"
    args = ["sumo", "stop-and-go", "--model", "idm", "--vehicles", "10", "--seconds", "20", "--out", str(out)]
    assert cli.main([*args, "--param", "accel=0.7:1.0"]) == 0
    assert "recording:" in capsys.readouterr().out
    population = (out / "population.csv").read_text().splitlines()
    header = population[0].split(",")
    accel = [float(row.split(",")[header.index("accel")]) for row in population[1:]]
    assert len(accel) == 10 and 0.7 <= min(accel) and max(accel) <= 1.0
    assert cli.main(["sumo", "following", "--sigma", "0.5", "--out", str(tmp_path / "x")]) == 2
    assert "parameter 'sigma' is not one of model 'eidm'" in capsys.readouterr().err


def test_docs_hold_the_population_tables() -> None:
    from riskwarn_env.sumo.population import population_markdown

    assert population_markdown() in Path("docs/sumo.md").read_text(encoding="utf-8")


def test_cli_warn_runs_the_co_simulation(tmp_path: Path, capsys) -> None:
    out = tmp_path / "cosim"
    args = ["sumo", "following", "--model", "idm", "--driverstate", "--vehicles", "6", "--seconds", "20"]
    assert cli.main([*args, "--warn", "ttc", "--equipped", "2", "--out", str(out)]) == 0
    assert "ttc warning on 2 equipped drivers" in capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    assert summary["cosim"]["config"]["system"] == "ttc" and len(summary["cosim"]["equipped_vehicles"]) == 2
    assert cli.main(["sumo", "following", "--warn", "ttc", "--out", str(tmp_path / "x")]) == 2
    assert "set driverstate=True" in capsys.readouterr().err


@pytest.mark.parametrize("scenario", ["following", "stop-and-go"])
def test_every_vehicle_is_on_the_road_at_the_start(scenario: str, tmp_path: Path) -> None:
    run = simulate({"scenario": scenario, "model": "krauss", "vehicles": 30, "seconds": 2.0}, tmp_path / "r")
    first = re.search(r'<timestep time="0.00">(.*?)</timestep>', run.fcd_path.read_text(), re.S).group(1)
    assert first.count("<vehicle ") == 30


def test_one_run_per_directory(tmp_path: Path) -> None:
    from riskwarn_env.evaluation.lock import DirectoryLock

    out = tmp_path / "run"
    held = DirectoryLock(out, "riskwarn sumo")
    try:
        with pytest.raises(ConfigError, match=r"is in use by a running riskwarn sumo \(pid \d+\)"):
            simulate({"scenario": "following", **SMALL}, out)
    finally:
        held.release()
    (out / ".staging-999999").mkdir()  # a killed run's leftovers go once the lock is ours
    simulate({"scenario": "following", **SMALL}, out)
    assert not list(out.glob(".staging-*"))


def test_the_cli_knows_the_co_simulations_choices_without_importing_it() -> None:
    from riskwarn_env.sumo import cli as sumo_cli
    from riskwarn_env.sumo import cosim

    assert sumo_cli.SYSTEMS_UNDER_TEST == cosim.SYSTEMS_UNDER_TEST
    assert sumo_cli.DEFAULT_EQUIPPED == cosim.DEFAULT_EQUIPPED
