"""riskwarn_env.sumo.crosscheck: the project's TTC against SUMO's SSM on hand-built and real SUMO runs."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from riskwarn_env.sumo import simulate
from riskwarn_env.sumo.crosscheck import CAUSES, main, ttc_crosscheck
from riskwarn_env.validation import ConfigError

TIMES_S = np.round(np.arange(31) * 0.1, 2)
"""The hand-built run: 3 s at SUMO's 0.1 s step."""
HEADER = """<?xml version="1.0" encoding="UTF-8"?>
<!-- generated on 2026-01-01T00:00:00 by Eclipse SUMO sumo 1.28.0
<sumoConfiguration>
    <input>
        <route-files value="routes.rou.xml"/>
    </input>
</sumoConfiguration>
-->
"""
ROUTES = """<routes>
    <vType id="car" length="5.00" width="1.80" minGap="2.50" vClass="passenger"/>
</routes>
"""


def _lateral(t: np.ndarray, lane_change: bool) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """The ego's y, angle and lane: in road_1, or changing to road_0 from 0.2 s at 4 m/s sideways."""
    if not lane_change:
        return np.full(t.size, -1.6), np.full(t.size, 90.0), ["road_1"] * t.size
    y = -1.6 - np.clip(4.0 * (t - 0.2), 0.0, 3.2)
    angle = np.where((t >= 0.2) & (t < 1.0), 90.0 + np.degrees(np.arctan2(4.0, 20.0)), 90.0)
    return y, angle, ["road_1" if yi > -3.2 else "road_0" for yi in y]


def _write_run(out: Path, *, lane_change: bool = False, ssm_factor: float = 1.0) -> Path:
    """Two cars in road_1 at constant speeds: ego "a" (front at 10 + 20 t) behind "b" (front at 65 + 10 t).

    Both 5 m long: bumper gap 50 − 10 t, closing at 10 m/s, TTC exactly 5 − t. The SSM log (scaled by
    ``ssm_factor``) says so; with ``lane_change`` the ego moves into road_0 (SSM: adjacent lanes from then on).
    """
    out.mkdir()
    y, angle, lane = _lateral(TIMES_S, lane_change)
    steps = []
    for k, t in enumerate(TIMES_S):
        xa, xb, gap = 10.0 + 20.0 * t, 65.0 + 10.0 * t, 50.0 - 10.0 * t
        steps.append(
            f'    <timestep time="{t:.2f}">\n'
            f'        <vehicle id="a" x="{xa:.2f}" y="{y[k]:.2f}" angle="{angle[k]:.2f}" type="car" speed="20.00" '
            f'lane="{lane[k]}" leaderID="b" leaderSpeed="10.00" leaderGap="{gap:.2f}"/>\n'
            f'        <vehicle id="b" x="{xb:.2f}" y="-1.60" angle="90.00" type="car" speed="10.00" '
            f'lane="road_1" leaderID="" leaderSpeed="-1.00" leaderGap="-1.00"/>\n'
            f"    </timestep>\n"
        )
    (out / "fcd.xml").write_text(HEADER + "<fcd-export>\n" + "".join(steps) + "</fcd-export>\n")
    (out / "routes.rou.xml").write_text(ROUTES)
    follows = [name == "road_1" for name in lane]  # SSM: following while the ego's lane is the foe's
    spans = {
        "timeSpan": " ".join(f"{t:.2f}" for t in TIMES_S),
        "typeSpan": " ".join("2" if f else "4" for f in follows),
        "TTCSpan": " ".join(
            f"{ssm_factor * (5.0 - t):.2f}" if f else "NA" for t, f in zip(TIMES_S, follows, strict=True)
        ),
    }
    children = "".join(f'        <{tag} values="{values}"/>\n' for tag, values in spans.items())
    conflict = f'    <conflict begin="0.00" end="1.00" ego="a" foe="b">\n{children}    </conflict>\n'
    (out / "ssm.xml").write_text(f"<SSMLog>\n{conflict}</SSMLog>\n")
    return out


def test_two_cars_at_constant_speeds_agree_exactly(tmp_path: Path) -> None:
    run = _write_run(tmp_path / "run")
    check = ttc_crosscheck(run / "fcd.xml", run / "ssm.xml")
    assert check.pairs == 30 and check.fraction == 1.0  # the last frame has no decision step
    assert check.excluded["no_scene_with_the_foe"] == 1
    np.testing.assert_allclose(check.ttc_s, 5.0 - TIMES_S[:30], rtol=0, atol=1e-9)
    np.testing.assert_allclose(check.ttc_s, check.ssm_ttc_s, rtol=0, atol=1e-9)
    np.testing.assert_allclose(check.gap_m, check.fcd_gap_m, rtol=0, atol=1e-9)
    np.testing.assert_allclose(check.closing_mps, 10.0, rtol=0, atol=1e-12)
    assert list(check.ego) == ["a"] * 30 and list(check.foe) == ["b"] * 30 and set(check.cause) == {""}
    assert check.summary()["within"] == 30 and check.causes() == []


def test_an_ego_leaving_the_lane_is_a_definition_difference(tmp_path: Path) -> None:
    run = _write_run(tmp_path / "run", lane_change=True)
    check = ttc_crosscheck(run / "fcd.xml", run / "ssm.xml")
    assert check.pairs == 6 and check.fraction == 0.0  # SSM follows until the ego's lane is road_0 (0.6 s)
    # the project's corridor follows the ego's logged path out of road_1 before the foe (55 m ahead) is reached
    assert set(check.cause) == {"ego_lane_change"} and np.isinf(check.gap_m).all()
    assert check.ttc_s.tolist() == [10.0] * 6  # no leader: the cap
    assert np.isnan(check.fraction_without("ego_lane_change"))
    row = check.causes()[0]
    assert (row["cause"], row["pairs"], row["whose"], row["share"]) == ("ego_lane_change", 6, "definition", 1.0)
    assert "ego_lane_change" in check.markdown()


def test_a_disagreeing_ssm_is_put_down_to_its_own_numbers(tmp_path: Path) -> None:
    run = _write_run(tmp_path / "run", ssm_factor=1.5)
    check = ttc_crosscheck(run / "fcd.xml", run / "ssm.xml")
    assert check.fraction == 0.0 and set(check.cause) == {"fcd_rounding"}  # FCD's own gap/speeds say 5 − t
    assert ttc_crosscheck(run / "fcd.xml", run / "ssm.xml", tolerance_rel=0.6).fraction == 1.0
    with pytest.raises(ConfigError, match="unknown cause"):
        check.fraction_without("bad luck")
    with pytest.raises(ConfigError, match="tolerance_s"):
        ttc_crosscheck(run / "fcd.xml", run / "ssm.xml", tolerance_s=-1.0)
    bare = re.sub(r' leader\w+="[^"]*"', "", (run / "fcd.xml").read_text())
    (run / "bare.xml").write_text(bare)
    with pytest.raises(ConfigError, match="no vehicle has a leaderID"):
        ttc_crosscheck(run / "bare.xml", run / "ssm.xml")
    (run / "summary.xml").write_text('<SSMLog><conflict begin="0" end="1" ego="a" foe="b"/></SSMLog>')
    with pytest.raises(ConfigError, match="needs per-step TTC"):
        ttc_crosscheck(run / "fcd.xml", run / "summary.xml")


def test_every_cause_says_whose_it_is() -> None:
    assert all(whose in ("ours", "definition", "recording", "rounding", "unexplained") for whose, _ in CAUSES.values())
    assert list(CAUSES)[-1] == "other"


MEASURED_FRACTION = 28 / 52
"""following, EIDM, 10 vehicles, 60 s, seed 0 (measured at e5bda64): 28 of 52 pairs agree; the 24 others are one
ego's lane change (the definition difference); every pair but those agrees."""


def test_a_real_sumo_run_agrees_but_where_the_definitions_differ(tmp_path: Path, capsys) -> None:
    run = simulate({"scenario": "following", "model": "eidm", "vehicles": 10, "seconds": 60.0, "seed": 0}, tmp_path)
    check = ttc_crosscheck(run.fcd_path, run.ssm_path)
    assert check.pairs >= 40 and check.fraction >= MEASURED_FRACTION - 0.1
    assert set(check.cause[check.cause != ""]) <= {"ego_lane_change", "fcd_rounding"}
    assert check.fraction_without("ego_lane_change") >= 0.95
    pairs = tmp_path.parent / "pairs.csv"
    assert main([str(tmp_path), "--pairs", str(pairs)]) == 0 and "pairs compared" in capsys.readouterr().out
    lines = pairs.read_text().splitlines()
    assert lines[0].startswith("ego,foe,time_s,ssm_ttc_s,ttc_s") and len(lines) == 1 + check.compared.size
