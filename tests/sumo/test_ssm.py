"""riskwarn_env.sumo.ssm: SUMO's SSM output read value by value, bad files refused, conflicts under thresholds."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from riskwarn_env.sumo.ssm import ENCOUNTER_TYPES, SsmEvent, read_ssm, ssm_conflicts
from riskwarn_env.validation import ConfigError

DATA = Path(__file__).parent / "data"
FIXTURE = DATA / "ssm_small.xml"
NAN = math.nan


def test_the_fixture_is_read_value_by_value() -> None:
    log = read_ssm(FIXTURE)
    assert len(log) == 4 and log.path == FIXTURE and log.egos == ("bike", "car0", "car1")
    follow = log.conflicts[0]
    assert (follow.ego, follow.foe, follow.begin_s, follow.end_s, follow.index) == ("car1", "car0", 1.0, 1.4, 0)
    np.testing.assert_array_equal(follow.time_s, [1.0, 1.1, 1.2, 1.3, 1.4])
    np.testing.assert_array_equal(follow.encounter_type, [2, 2, 2, 2, 18])
    np.testing.assert_array_equal(follow.ttc_s, [NAN, 1.65, 1.40, 1.30, NAN])
    np.testing.assert_array_equal(follow.drac_mps2, [NAN, 3.03, 3.57, 3.85, NAN])
    np.testing.assert_array_equal(follow.ego_position_m[:, 0], [10.0, 12.0, 14.0, 16.0, 18.0])
    np.testing.assert_array_equal(follow.ego_position_m[:, 1], [-1.6] * 5)
    np.testing.assert_array_equal(follow.foe_velocity_mps, [[10.0, 0.0]] * 5)
    np.testing.assert_array_equal(follow.conflict_point_m[3:], [[23.5, -1.6], [NAN, NAN]])
    assert follow.min_ttc.time_s == 1.3 and follow.min_ttc.value == 1.3 and follow.min_ttc.encounter_type == 2
    assert follow.min_ttc.position_m == (23.5, -1.6) and follow.min_ttc.speed_mps == 20.0
    assert follow.max_drac.value == 3.85
    pet = follow.pet
    assert math.isnan(pet.time_s) and math.isnan(pet.value) and pet.encounter_type == -1
    assert math.isnan(pet.position_m[0]) and math.isnan(pet.speed_mps)
    assert list(follow.spans["egoLane"]) == ["road_0"] * 5 and np.isnan(follow.spans["PPETSpan"]).all()
    assert not follow.time_s.flags.writeable


def test_crossings_3d_positions_and_conflicts_without_trajectories() -> None:
    log = read_ssm(FIXTURE)
    crossing, summary_only = log.conflicts[2], log.conflicts[3]
    np.testing.assert_array_equal(crossing.ego_position_m[:, 1], [40.0, 41.0, 42.0, 43.0])  # z dropped
    assert [ENCOUNTER_TYPES[int(k)] for k in crossing.encounter_type] == [
        "CROSSING_FOLLOWER", "CROSSING_FOLLOWER", "FOE_LEFT_CONFLICT_AREA", "BOTH_LEFT_CONFLICT_AREA",
    ]  # fmt: skip
    assert (crossing.pet.time_s, crossing.pet.value, crossing.pet.encounter_type) == (5.3, 0.8, 17)
    assert summary_only.time_s.size == 0 and summary_only.encounter_type.size == 0
    assert summary_only.ttc_s is None and summary_only.ego_position_m is None
    assert summary_only.min_ttc.value == 1.1 and math.isnan(summary_only.max_drac.speed_mps)
    assert [c.foe for c in log.of("car1")] == ["car0", "bike"]


def test_conflicts_under_the_thresholds() -> None:
    events = ssm_conflicts(read_ssm(FIXTURE))
    assert set(events) == {"bike", "car0", "car1"}
    assert events["car1"] == (
        SsmEvent("car1", "car0", "DRAC", 1.2, 3.85, 2, 0),  # 3.57 and 3.85 above 3.4 from 1.2 s on
        SsmEvent("car1", "car0", "TTC", 1.2, 1.3, 2, 0),  # 1.40 and 1.30 below 1.5 s
        SsmEvent("car1", "bike", "TTC", 8.0, 1.1, 2, 3),  # no trajectories: the summary
    )
    assert [(e.measure, e.time_s, e.value) for e in events["bike"]] == [
        ("DRAC", 5.0, 4.2), ("TTC", 5.0, 0.31), ("PET", 5.3, 0.8),
    ]  # fmt: skip
    assert events["car0"] == ()  # the leader's view of car1's approach is car1's conflict
    as_leader = ssm_conflicts(read_ssm(FIXTURE), ego_follows=False)["car0"]
    assert [(e.measure, e.encounter_type) for e in as_leader] == [("DRAC", 3), ("TTC", 3)]
    stricter = ssm_conflicts(read_ssm(FIXTURE), ttc_s=1.35, drac_mps2=4.0, pet_s=0.5)
    assert [(e.measure, e.value) for e in stricter["car1"]] == [("TTC", 1.3), ("TTC", 1.1)]
    assert [e.measure for e in stricter["bike"]] == ["DRAC", "TTC"]
    with pytest.raises(ConfigError, match="ttc_s"):
        ssm_conflicts(read_ssm(FIXTURE), ttc_s=0.0)


def _edited(tmp_path: Path, old: str, new: str, count: int = 1) -> Path:
    text = FIXTURE.read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / "ssm.xml"
    path.write_text(text.replace(old, new, count), encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('<TTCSpan values="NA 1.65', '<TTCSpan values="NA abc', r"conflict 0 \(ego='car1', foe='car0'.*TTCSpan holds"),
        ('<TTCSpan values="NA 1.65', '<TTCSpan values="NA nan', "TTCSpan holds a value that is not finite"),
        ('<TTCSpan values="NA 1.65 1.40', '<TTCSpan values="NA 1.40', "<TTCSpan> has 4 values for 5 times"),
        ('"1.00 1.10 1.20', '"1.00 1.20 1.10', "timeSpan must hold ascending times"),
        ('<typeSpan values="2 2', '<typeSpan values="2.5 2', "typeSpan must hold non-negative integer"),
        ('ego="car1" foe="car0"', 'foe="car0"', "needs non-empty ego and foe"),
        ('begin="1.00" end="1.40" ego="car1"', 'begin="soon" end="1.40" ego="car1"', "begin='soon' is not a number"),
        ('begin="1.00" end="1.40" ego="car1"', 'begin="2.00" end="1.40" ego="car1"', "ends .* before it begins"),
        ('"10.00,-1.60 12.00', '"10.00 12.00', "egoPosition must hold x,y coordinates"),
        ('type="2" value="1.30"', 'type="two" value="1.30"', "minTTC type='two' is not a number"),
        ('<typeSpan values="2 2 2 2 18"/>', "", "has a <timeSpan> but no <typeSpan>"),
        ('<timeSpan values="1.00 1.10 1.20 1.30 1.40"/>', "", r"no <timeSpan>"),
        ("<PPETSpan values", "<TTCSpan values", "has <TTCSpan> twice"),
        ("</SSMLog>", "", "not well-formed XML at line"),
        ("<SSMLog>", "<fcd-export>", "the root element is <fcd-export>"),
    ],
)
def test_bad_files_name_the_file_and_the_problem(tmp_path: Path, old: str, new: str, message: str) -> None:
    path = _edited(tmp_path, old, new)
    with pytest.raises(ConfigError, match=message) as error:
        read_ssm(path)
    assert str(path) in str(error.value)


def test_unreadable_empty_and_foreign_files(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="cannot be read"):
        read_ssm(tmp_path / "missing.xml")
    with pytest.raises(ConfigError, match="cannot be read"):
        read_ssm(tmp_path)
    (tmp_path / "empty.xml").write_bytes(b"")
    with pytest.raises(ConfigError, match="is empty"):
        read_ssm(tmp_path / "empty.xml")
    (tmp_path / "binary.xml").write_bytes(b"\x00\x01\x02PK")
    with pytest.raises(ConfigError, match="not well-formed XML at line 1"):
        read_ssm(tmp_path / "binary.xml")
    (tmp_path / "none.xml").write_text("<SSMLog>\n</SSMLog>\n", encoding="utf-8")
    assert len(read_ssm(tmp_path / "none.xml")) == 0 and ssm_conflicts(read_ssm(tmp_path / "none.xml")) == {}
