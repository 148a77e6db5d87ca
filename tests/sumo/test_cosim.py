"""The closed loop with SUMO (riskwarn_env.sumo.cosim): warnings end distractions through the driver state device."""

import csv
import itertools
import json

import numpy as np
import pytest

from riskwarn_env.sumo import simulate
from riskwarn_env.sumo.config import SumoConfig
from riskwarn_env.sumo.cosim import CosimConfig, CosimHook, cosimulate, distraction_schedule, equipped_vehicles
from riskwarn_env.validation import ConfigError

pytest.importorskip("libsumo")

CONFIG = {
    "scenario": "following",
    "model": "krauss",
    "vehicles": 12,
    "seconds": 40.0,
    "seed": 1,
    "driverstate": True,
    "params": {"initialAwareness": 1.0},
}
"""A short platoon: scripted hard brakes from 5 s on, every driver attentive (awareness 1) between distractions."""
DISTRACTION = {"rate_per_min": 20.0, "mean_duration_s": 8.0}
"""Long and frequent distractions: some of them meet a warning within 40 s."""


def _rows(path):
    with open(path, newline="") as file:
        return list(csv.DictReader(file))


def _body(path):
    """An XML output without SUMO's header comment (it holds the time of the run)."""
    text = path.read_text()
    return text[text.index("-->") :]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """The personalized system in the loop: 2 of its warnings meet a distraction (seed 1)."""
    return cosimulate(CONFIG, tmp_path_factory.mktemp("run"), "personalized", equipped=4, distraction=DISTRACTION)


def test_a_warning_onset_ends_the_distraction_after_the_reaction_time(run):
    rows = _rows(run.out / "warnings.csv")
    ended = [e for e in _rows(run.out / "distraction.csv") if e["ended_by_warning"] == "1"]
    assert ended, "no distraction met a warning: the test run needs another seed"
    for episode in ended:
        own = [r for r in rows if r["vehicle"] == episode["vehicle"]]
        end_s = float(episode["end_s"])
        onset = [
            r
            for before, r in itertools.pairwise(own)
            if r["personalized_warning"] == "1"
            and before["personalized_warning"] == "0"
            and abs(float(r["time_s"]) + 1.0 - end_s) < 1e-6
        ]
        assert len(onset) == 1 and onset[0]["distracted"] == "1" and float(onset[0]["awareness"]) == pytest.approx(0.1)
        assert end_s < float(episode["planned_end_s"])
        after = [r for r in own if end_s <= float(r["time_s"]) < float(episode["planned_end_s"])]
        assert after and all(float(r["awareness"]) == 1.0 and r["distracted"] == "0" for r in after)  # read back
    counts = run.summary["cosim"]["counts"]["equipped"]
    assert counts["distractions_ended_by_warning"] == len(ended) and counts["personalized_warnings"] > 0


def test_the_episode_log_is_every_distraction_sumo_drove_with(run):
    episodes = _rows(run.out / "distraction.csv")
    for row in _rows(run.out / "warnings.csv"):  # the awareness SUMO reports, against the log
        t = float(row["time_s"])
        inside = [
            e for e in episodes if e["vehicle"] == row["vehicle"] and float(e["start_s"]) <= t < float(e["end_s"])
        ]
        assert (float(row["awareness"]) == pytest.approx(0.1)) == bool(inside) == (row["distracted"] == "1"), row


def test_the_episode_log_keeps_a_distraction_that_began_before_the_vehicle_entered():
    hook = CosimHook(SumoConfig(**CONFIG), CosimConfig(equipped=2))
    hook.starts[:] = hook.ends[:] = np.inf
    hook.starts[0, :3], hook.ends[0, :3] = [5.0, 10.03, 35.0], [9.0, 10.07, 40.0]  # before entry, between steps, after
    hook.planned_ends[:] = hook.ends
    hook.first_s[0], hook.last_s[0] = 7.0, 30.0
    hook.starts[1, 0], hook.ends[1, 0] = 1.0, 2.0  # vehicle 1 never drove
    (episode,) = hook._episodes()
    assert (episode["vehicle"], episode["start_s"], episode["end_s"]) == ("veh0", 7.0, 9.0)


def test_the_counts_are_the_onsets_and_include_sumos_ssm_conflicts(run):
    onsets = _rows(run.out / "onsets.csv")
    counts = run.summary["cosim"]["counts"]
    kinds = ("hard_brake", "leader_conflict", "ssm_ttc_conflict", "ssm_drac_conflict", "ssm_pet_conflict")
    for kind in kinds:
        assert counts["all"][f"{kind}s"] == sum(o["kind"] == kind for o in onsets)
        assert counts["equipped"][f"{kind}s"] == sum(o["kind"] == kind and o["equipped"] == "1" for o in onsets)
    assert counts["equipped"]["scene_conflicts"] == sum(o["kind"] == "scene_conflict" for o in onsets)
    assert counts["all"]["hard_brakes"] > 0 and (run.out / "ssm.xml").is_file()  # read; no SSM conflict in 40 s
    km = counts["all"]["vehicle_km"]
    assert counts["all"]["hard_brakes_per_100km"] == pytest.approx(100.0 * counts["all"]["hard_brakes"] / km, abs=1e-3)


def test_the_same_seed_and_system_give_the_same_outputs(run, tmp_path):
    again = cosimulate(CONFIG, tmp_path, "personalized", equipped=4, distraction=DISTRACTION)
    for name in ("warnings.csv", "distraction.csv", "onsets.csv", "population.csv", "events.json"):
        assert (again.out / name).read_bytes() == (run.out / name).read_bytes(), name
    assert _body(again.fcd_path) == _body(run.fcd_path)
    assert again.summary["cosim"]["counts"] == run.summary["cosim"]["counts"]
    assert again.summary["fingerprint"] == run.summary["fingerprint"] != SumoConfig(**CONFIG).fingerprint


def test_a_finished_cosimulation_is_returned_and_a_plain_run_is_not_confused_with_it(run):
    before = (run.out / "warnings.csv").stat().st_mtime_ns
    again = cosimulate(CONFIG, run.out, "personalized", equipped=4, distraction=DISTRACTION)
    assert again.summary == run.summary and (run.out / "warnings.csv").stat().st_mtime_ns == before
    with pytest.raises(ConfigError, match="another config"):
        simulate(CONFIG, run.out)  # a run warnings changed is not the config's plain run
    with pytest.raises(ConfigError, match="another config"):
        cosimulate(CONFIG, run.out, "baseline", equipped=4, distraction=DISTRACTION)


def test_system_none_without_distraction_gives_exactly_simulates_fcd(tmp_path):
    config = {**CONFIG, "seconds": 20.0}
    plain = simulate(config, tmp_path / "plain")
    watched = cosimulate(config, tmp_path / "watched", "none", equipped=3, distraction={"rate_per_min": 0.0})
    assert _body(watched.fcd_path) == _body(plain.fcd_path)
    assert len(_rows(watched.out / "warnings.csv")) > 0  # the systems ran and read SUMO, and changed nothing
    assert watched.summary["cosim"]["counts"]["all"]["distractions"] == 0


def test_the_equipped_vehicles_and_the_distractions_are_drawn_from_the_seed():
    config = SumoConfig(**CONFIG)
    assert equipped_vehicles(config, 4) == equipped_vehicles(config, 4)
    assert set(equipped_vehicles(config, 3)) <= set(equipped_vehicles(config, 6))  # nested: more equip more
    assert equipped_vehicles(config, 4) != equipped_vehicles(config.replace(seed=4), 4)
    distraction = CosimConfig(distraction={"rate_per_min": 6.0, "mean_duration_s": 2.0}).distraction
    starts, ends = distraction_schedule(config.replace(seconds=36000.0, vehicles=2), distraction)
    used = starts < 36000.0
    durations = ends[used] - starts[used]
    attentive = starts[:, 1:][used[:, 1:]] - ends[:, :-1][used[:, 1:]]
    assert durations.mean() == pytest.approx(2.0, rel=0.1) and attentive.mean() == pytest.approx(10.0, rel=0.1)
    only = distraction_schedule(config, distraction, [1])[0]
    assert (only[[0, *range(2, 12)]] == float("inf")).all() and (only[1] < 40.0).any()


@pytest.mark.parametrize(
    ("config", "options", "match"),
    [
        (CONFIG, {"system": "wish"}, r"system='wish' is not allowed"),
        ({**CONFIG, "model": "eidm"}, {}, r"driverstate=True: SUMO's driver state device acts on the models"),
        (
            {**CONFIG, "driverstate": False, "params": {}},
            {},
            r"driverstate=False: the co-simulation acts on SUMO's driver state",
        ),
        (CONFIG, {"equipped": 13}, r"equipped=13 is out of range; allowed: \[0, 12\]"),
        (CONFIG, {"equipped": -1}, r"equipped=-1 must be an integer"),
        (CONFIG, {"equipped": 2.0}, r"equipped=2.0 must be an integer"),
        (CONFIG, {"distraction": {"rate": 2}}, r"unknown DistractionConfig key\(s\) \['rate'\]"),
        (CONFIG, {"distraction": {"awareness": 0.0}}, r"distraction.awareness=0.0 is out of range"),
        (CONFIG, {"distraction": {"drivers": "some"}}, r"distraction.drivers='some' is not allowed"),
        (CONFIG, {"distraction": "often"}, r"distraction='often' must be a mapping"),
        (CONFIG, {"scenes": {"others_path": "logged"}}, r"scenes.others_path='logged': a live SUMO run"),
        (CONFIG, {"scenes": {"step_s": 0.25}}, r"step_s=0.25 is not a whole number of frames"),
        (CONFIG, {"estimator": "oracle"}, r"estimator='oracle' is not allowed"),
        (CONFIG, {"personalize_every_s": 0.0}, r"personalize_every_s=0.0 is out of range"),
        (CONFIG, {"nope": 1}, r"unknown CosimConfig key\(s\) \['nope'\]"),
    ],
)
def test_bad_inputs_are_refused_naming_the_key_before_anything_is_written(tmp_path, config, options, match):
    with pytest.raises(ConfigError, match=match):
        cosimulate(config, tmp_path / "out", **options)
    assert not (tmp_path / "out").exists()


def test_the_cosim_config_follows_the_one_config_pattern():
    default = CosimConfig()
    assert CosimConfig.from_dict(json.loads(json.dumps(default.to_dict()))).to_dict() == default.to_dict()
    changed = default.replace(distraction={"awareness": 0.2})
    assert changed.distraction.awareness == 0.2 and changed.distraction.rate_per_min == default.distraction.rate_per_min
    assert default.warning_config.estimator == "robust"
