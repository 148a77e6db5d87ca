"""SUMO FCD: the hand-written fixture (tests/recordings/data/sumo) value by value, real SUMO runs (footprints, the
leader gap, the velocity from speed and speedLat, a drive), SUMO's vClass defaults, bad inputs, the replay's vtypes."""

import json
import math
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from riskwarn_env import ConfigError
from riskwarn_env.cli import main as cli
from riskwarn_env.evaluation.replay import RecordingReplayConfig
from riskwarn_env.recordings import Recording, detect_format, drive, load_recording
from riskwarn_env.recordings.sumo_fcd import FRAME, VCLASS_ALIASES, VCLASS_FOOTPRINTS_M, read_sumo_fcd

DATA = Path(__file__).parent / "data"
SUMO = DATA / "sumo"
HAVE_SUMO = shutil.which("sumo") is not None and shutil.which("netconvert") is not None
needs_sumo = pytest.mark.skipif(not HAVE_SUMO, reason="SUMO's sumo and netconvert (the sumo extra) are not installed")


def raw_vehicles(path):
    """{(SUMO id, time): attributes} of every vehicle element of an FCD file, as written."""
    return {
        (v.get("id"), float(step.get("time"))): v.attrib
        for step in ET.parse(path).getroot().iter("timestep")
        for v in step.iter("vehicle")
    }


@pytest.fixture
def fixture_dir(tmp_path):
    for name in ("fcd.xml", "routes.rou.xml"):
        shutil.copy(SUMO / name, tmp_path / name)
    return tmp_path


def edit(path, old, new):
    """Replace the first ``old`` (it must be there) in the file ``path``."""
    text = path.read_text()
    assert old in text, old
    path.write_text(text.replace(old, new, 1))
    return path


# -- (a) the hand-written fixture, value by value


def test_the_fixture_reads_as_three_tracks_with_their_vtypes_footprints():
    recording = load_recording(SUMO / "fcd.xml")
    assert recording.source == "sumo" and recording.frame_rate_hz == 10.0 and recording.track_ids == (0, 1, 2)
    meta = recording.metadata
    assert meta["sumo_ids"] == {"0": "lorry", "1": "ego", "2": "merger"}  # first appearance, not alphabetical
    assert meta["sumo_types"] == {"0": "lorry", "1": "car", "2": "DEFAULT_VEHTYPE"}
    assert recording.agent_type == ("truck", "car", "car")  # vClass passenger -> car
    assert recording.length_m.tolist() == [12.0, 4.5, 5.0]  # lorry: its vType in a vTypeDistribution
    assert recording.width_m.tolist() == [2.4, 1.8, 1.8]  # lorry: no width -> truck's 2.4; merger: SUMO's default car
    assert meta["frame"] == FRAME and meta["step_length_s"] == 0.1 and meta["file"] == "fcd.xml"
    assert meta["not_read"] == {"person": 2, "container": 0} and meta["sumo_version"] == "1.28.0"
    assert "speed_limit_mps" not in meta and meta["net_file"] == "net.net.xml"  # the fixture has no net file


def test_centres_headings_and_velocities_follow_the_conversion_value_by_value():
    recording = load_recording(SUMO / "fcd.xml")
    raw = raw_vehicles(SUMO / "fcd.xml")
    for track in recording:
        sumo_id = recording.metadata["sumo_ids"][str(track.track_id)]
        for k, t in enumerate(track.t_s.tolist()):
            a = raw[(sumo_id, t)]
            x, y, angle, speed = (float(a[key]) for key in ("x", "y", "angle", "speed"))
            h = math.radians(90.0 - angle)
            h = h + 2.0 * math.pi if h <= -math.pi else h
            v = math.hypot(speed, float(a["speedLat"])) if "speedLat" in a else speed
            assert track.heading_rad[k] == pytest.approx(h, abs=1e-12)
            assert track.x_m[k] == pytest.approx(x - track.length_m / 2.0 * math.cos(h), abs=1e-9)
            assert track.y_m[k] == pytest.approx(y - track.length_m / 2.0 * math.sin(h), abs=1e-9)
            assert track.vx_mps[k] == pytest.approx(v * math.cos(h), abs=1e-9)
            assert track.vy_mps[k] == pytest.approx(v * math.sin(h), abs=1e-9)


def test_the_fixture_s_vehicles_by_hand():
    recording = load_recording(SUMO / "fcd.xml")
    lorry, ego, merger = (recording.track(i) for i in (0, 1, 2))
    np.testing.assert_allclose(ego.t_s, np.arange(10) / 10.0, atol=1e-12)
    np.testing.assert_allclose(ego.x_m, 100.0 + 20.0 * ego.t_s - 2.25, atol=1e-9)  # front - 4.5 / 2 along +x
    assert (
        ego.y_m.tolist() == [-4.8] * 10
        and ego.heading_rad.tolist() == [0.0] * 10
        and ego.vx_mps.tolist() == [20.0] * 10
    )
    assert lorry.heading_rad.tolist() == [math.pi] * 10  # angle 270 (west): radians(-180) wrapped to +π
    np.testing.assert_allclose(lorry.x_m, 400.0 - 15.0 * lorry.t_s + 6.0, atol=1e-9)  # the centre is east of its front
    np.testing.assert_allclose(lorry.vx_mps, -15.0, atol=1e-12)
    np.testing.assert_allclose(merger.t_s, np.arange(1, 10) / 10.0, atol=1e-12)  # appears at 0.1 s
    # its lane change: speedLat 4 m/s to the left, the angle 80.91° = 90° − atan2(4, 25): along the lane it keeps
    # 25 m/s and across it 4 m/s, as its positions step (2.5 m and 0.4 m per 0.1 s)
    assert merger.heading_rad[0] == 0.0 and merger.heading_rad[1] == pytest.approx(math.radians(9.09))
    np.testing.assert_allclose(merger.vx_mps[1:], 25.0, atol=0.01)
    np.testing.assert_allclose(merger.vy_mps[1:], 4.0, atol=0.01)
    np.testing.assert_allclose(np.diff(merger.y_m[1:]) / 0.1, 4.0, atol=1e-6)


def test_integer_sumo_ids_are_the_track_ids(fixture_dir):
    path = fixture_dir / "fcd.xml"
    for old, new in (('id="lorry"', 'id="7"'), ('id="ego"', 'id="3"'), ('id="merger"', 'id="12"')):
        path.write_text(path.read_text().replace(old, new))
    recording = load_recording(path)
    assert recording.track_ids == (3, 7, 12)
    assert recording.metadata["sumo_ids"] == {"7": "7", "3": "3", "12": "12"}
    assert recording.track(7).length_m == 12.0


def test_an_id_with_leading_zeros_keeps_the_first_appearance_numbering(fixture_dir):
    path = fixture_dir / "fcd.xml"
    path.write_text(path.read_text().replace('id="lorry"', 'id="007"').replace('id="ego"', 'id="7"'))
    assert load_recording(path).metadata["sumo_ids"] == {"0": "007", "1": "7", "2": "merger"}


def test_the_format_is_detected_and_given_vtypes_replace_the_configuration_s_files(tmp_path):
    assert detect_format(SUMO / "fcd.xml") == "sumo"
    assert load_recording(SUMO / "fcd.xml", format="sumo").track_ids == (0, 1, 2)
    alone = tmp_path / "fcd.xml"
    shutil.copy(SUMO / "fcd.xml", alone)  # no routes.rou.xml beside it
    with pytest.raises(ConfigError, match=r"vType\(s\) \['lorry', 'car'\] are defined nowhere: looked in '.*routes"):
        load_recording(alone)
    recording = load_recording(alone, vtypes=SUMO / "routes.rou.xml")
    assert recording.length_m.tolist() == [12.0, 4.5, 5.0]
    assert load_recording(alone, vtypes=[str(SUMO / "routes.rou.xml")]).width_m.tolist() == [2.4, 1.8, 1.8]


def test_libsumo_s_configuration_comment_is_read_too(fixture_dir):
    path = fixture_dir / "fcd.xml"
    path.write_text(path.read_text().replace("sumoConfiguration", "libsumoConfiguration"))  # SUMO run by libsumo
    assert load_recording(path).length_m.tolist() == [12.0, 4.5, 5.0]


def test_paths_of_the_configuration_start_where_its_fcd_output_does(tmp_path):
    (tmp_path / "out").mkdir()
    path = tmp_path / "out" / "fcd.xml"
    shutil.copy(SUMO / "fcd.xml", path)
    shutil.copy(SUMO / "routes.rou.xml", tmp_path / "routes.rou.xml")  # sumo -r routes.rou.xml --fcd-output out/fcd.xml
    edit(path, '<fcd-output value="fcd.xml"/>', '<fcd-output value="out/fcd.xml"/>')
    assert load_recording(path).length_m.tolist() == [12.0, 4.5, 5.0]


# -- (b) real SUMO runs


NODES = '<nodes><node id="a" x="0" y="0"/><node id="b" x="2000" y="0"/></nodes>'
EDGES = '<edges><edge id="ab" from="a" to="b" numLanes="2" speed="30"/></edges>'
ROUTES = """<routes>
    <vType id="car" length="4.5" width="1.8" minGap="2.0" vClass="passenger" sigma="0"/>
    <vType id="lorry" length="12.0" width="2.5" minGap="3.0" vClass="truck" maxSpeed="18"/>
    <vTypeDistribution id="bikes">
        <vType id="moto" vClass="motorcycle" minGap="1.5"/>
    </vTypeDistribution>
    <route id="r" edges="ab"/>
    <vehicle id="slow" type="lorry" route="r" depart="0" departLane="0" departPos="120" departSpeed="15"/>
    <vehicle id="fast" type="car" route="r" depart="0" departLane="0" departPos="60" departSpeed="28"/>
    <vehicle id="left" type="car" route="r" depart="0" departLane="1" departPos="80" departSpeed="25"/>
    <vehicle id="plain" route="r" depart="1" departLane="0" departPos="10" departSpeed="25"/>
    <vehicle id="bike" type="bikes" route="r" depart="2" departLane="1" departPos="5" departSpeed="25"/>
</routes>
"""


def sumo_run(directory, *options):
    """netconvert a two-lane straight road, run SUMO 20 s on it with ``options``; the FCD's path."""
    directory.mkdir(exist_ok=True)
    (directory / "nodes.nod.xml").write_text(NODES)
    (directory / "edges.edg.xml").write_text(EDGES)
    (directory / "routes.rou.xml").write_text(ROUTES)
    run = {"cwd": directory, "check": True, "capture_output": True}
    subprocess.run(["netconvert", "-n", "nodes.nod.xml", "-e", "edges.edg.xml", "-o", "net.net.xml"], **run)
    base = ["sumo", "-n", "net.net.xml", "-r", "routes.rou.xml", "--fcd-output", "fcd.xml", "--end", "20"]
    subprocess.run([*base, "--step-length", "0.1", "--no-step-log", "--seed", "1", *options], **run)
    return directory / "fcd.xml"


@pytest.fixture(scope="module")
def real_run(tmp_path_factory):
    if not HAVE_SUMO:
        pytest.skip("SUMO's sumo and netconvert (the sumo extra) are not installed")
    options = ("--fcd-output.acceleration", "--fcd-output.max-leader-distance", "200", "--lanechange.duration", "3")
    path = sumo_run(tmp_path_factory.mktemp("sumo") / "run", *options)
    return path, load_recording(path)


@needs_sumo
def test_a_real_run_loads_with_every_vehicle_a_track_of_its_vtype_s_footprint(real_run):
    path, recording = real_run
    raw = raw_vehicles(path)
    assert recording.source == "sumo" and recording.frame_rate_hz == pytest.approx(10.0) and not recording.skipped
    assert sorted(recording.metadata["sumo_ids"].values()) == sorted({sumo_id for sumo_id, _ in raw})
    footprints = {"car": (4.5, 1.8, "car"), "lorry": (12.0, 2.5, "truck"), "moto": (2.2, 0.9, "motorcycle")}
    footprints["DEFAULT_VEHTYPE"] = (5.0, 1.8, "car")
    for track in recording:
        kind = recording.metadata["sumo_types"][str(track.track_id)]
        assert (track.length_m, track.width_m, track.agent_type) == footprints[kind]
        sumo_id = recording.metadata["sumo_ids"][str(track.track_id)]
        assert len(track) == sum(1 for key in raw if key[0] == sumo_id)
    assert recording.metadata["speed_limit_mps"] == 30.0 and recording.metadata["step_length_s"] == pytest.approx(0.1)
    lane_changes = {v["id"] for v in raw.values() if float(v["angle"]) != 90.0}
    assert "fast" in lane_changes  # it overtakes the lorry: the run has a lane change


@needs_sumo
def test_leader_gap_is_the_bumper_gap_from_the_follower_s_front_to_the_leader_s_rear(real_run):
    """FCD's leaderGap is getLeader's gap + the follower's minGap (MSFCDExport): the whole front-to-rear gap,
    not that plus minGap. Checked here from the positions: rear of the leader − front of the follower."""
    path, recording = real_run
    by_sumo_id = {sumo_id: int(track_id) for track_id, sumo_id in recording.metadata["sumo_ids"].items()}
    min_gap = {"car": 2.0, "lorry": 3.0, "moto": 1.5, "DEFAULT_VEHTYPE": 2.5}
    checked = 0
    for (sumo_id, t), a in raw_vehicles(path).items():
        if not a.get("leaderID"):
            continue
        leader = recording.track(by_sumo_id[a["leaderID"]])
        k = int(np.argmin(np.abs(leader.t_s - t)))
        rear_x = leader.x_m[k] - leader.length_m / 2.0 * math.cos(leader.heading_rad[k])
        gap = rear_x - float(a["x"])  # along the straight road (+x)
        assert gap == pytest.approx(float(a["leaderGap"]), abs=0.05), (sumo_id, t)
        assert abs(gap - float(a["leaderGap"]) - min_gap[a["type"]]) > 1.0  # minGap is not on top of it
        checked += 1
    assert checked > 100


@needs_sumo
def test_a_drive_runs_on_a_track_of_the_real_run(real_run):
    _, recording = real_run
    ego = recording.track(0)
    steps = list(drive(recording, 0, {"step_s": 0.2}))
    assert len(steps) == (len(ego) - 1) // 2 and steps[0].other_ids
    np.testing.assert_allclose([s.ego_speed_mps for s in steps], ego.speed_mps[: 2 * len(steps) : 2], atol=1e-9)


@needs_sumo
def test_the_velocity_from_speed_and_speed_lat_matches_the_positions_steps(tmp_path):
    """In the sublane model SUMO writes speedLat, and its angle already turns by atan2(speedLat, speed): the velocity
    is hypot(speed, speedLat) along the heading. Adding speedLat across the heading on top would count it twice."""
    options = (
        "--lateral-resolution",
        "0.8",
        "--precision",
        "6",
        "--fcd-output.attributes",
        "x,y,angle,speed,speedLat,type",
    )
    path = sumo_run(tmp_path, *options)
    recording = load_recording(path)
    track_of = {sumo_id: recording.track(int(i)) for i, sumo_id in recording.metadata["sumo_ids"].items()}
    raw = raw_vehicles(path)
    ours, twice = [], []
    for (sumo_id, t), a in raw.items():
        before, lateral = raw.get((sumo_id, round(t - 0.1, 6))), float(a["speedLat"])
        if before is None or abs(lateral) < 0.1:
            continue  # the steps of lane changes only
        stepped = np.array([float(a[c]) - float(before[c]) for c in "xy"]) / 0.1  # the front bumper's step into t
        track = track_of[sumo_id]
        k = int(np.argmin(np.abs(track.t_s - t)))
        ours.append(np.hypot(*(stepped - (track.vx_mps[k], track.vy_mps[k]))))
        h, speed = math.radians(90.0 - float(a["angle"])), float(a["speed"])
        added = np.array([speed * math.cos(h) - lateral * math.sin(h), speed * math.sin(h) + lateral * math.cos(h)])
        twice.append(np.hypot(*(stepped - added)))
    assert len(ours) > 10  # lane changes happened
    # SUMO turns the body a little after the motion (its angle offset lags atan2(speedLat, speed) when a vehicle
    # moves less than its length per step): 0.06 m/s in the median here; counting speedLat twice: 0.7 m/s
    assert np.median(ours) < 0.1 and max(ours) < 0.5 and np.median(twice) > 0.5


@needs_sumo
def test_the_vclass_defaults_are_sumo_s(tmp_path):
    libsumo = pytest.importorskip("libsumo", reason="libsumo (the sumo extra) reports SUMO's own defaults")
    sumo_run(tmp_path)
    classes = [*VCLASS_FOOTPRINTS_M, *VCLASS_ALIASES]
    vtypes = "".join(f'<vType id="t_{name}" vClass="{name}"/>' for name in classes)
    (tmp_path / "types.add.xml").write_text(f"<additional>{vtypes}</additional>")
    libsumo.start(["sumo", "-n", str(tmp_path / "net.net.xml"), "-a", str(tmp_path / "types.add.xml"), "--no-step-log"])
    try:
        sumo = {
            name: (libsumo.vehicletype.getLength(f"t_{name}"), libsumo.vehicletype.getWidth(f"t_{name}"))
            for name in classes
        }
        default = libsumo.vehicletype.getLength("DEFAULT_VEHTYPE"), libsumo.vehicletype.getWidth("DEFAULT_VEHTYPE")
    finally:
        libsumo.close()
    for name in classes:
        assert sumo[name] == pytest.approx(VCLASS_FOOTPRINTS_M[VCLASS_ALIASES.get(name, name)], abs=1e-9), name
    assert default == (5.0, 1.8)  # DEFAULT_VEHTYPE: a passenger car


# -- (c) bad inputs: a clear ConfigError naming the file (and the vehicle and time where there is one)


def test_a_file_that_is_no_fcd_is_refused_naming_its_root(tmp_path):
    with pytest.raises(ConfigError, match=r"routes.rou.xml': an XML file whose root element is <routes>; the XML"):
        load_recording(SUMO / "routes.rou.xml")
    with pytest.raises(ConfigError, match=r"routes.rou.xml': the root element is <routes>; expected <fcd-export>"):
        load_recording(SUMO / "routes.rou.xml", format="sumo")
    with pytest.raises(ConfigError, match=r"own_format.csv': the file is not XML .*expected SUMO's FCD XML"):
        load_recording(DATA / "own_format.csv", format="sumo")
    (tmp_path / "empty.xml").write_text("")
    with pytest.raises(ConfigError, match=r"the file is empty"):
        read_sumo_fcd(tmp_path / "empty.xml")


def test_a_cut_off_file_is_refused_as_not_well_formed(fixture_dir):
    path = fixture_dir / "fcd.xml"
    text = path.read_text()
    for cut, error in ((300, "unclosed token"), (14, "no element found")):  # inside a vehicle; before the root's end
        path.write_text(text[:-cut])
        with pytest.raises(
            ConfigError, match=rf"fcd.xml': not well-formed XML: {error}: line \d+.*the file ends early"
        ):
            load_recording(path)


def test_an_unknown_vtype_names_the_files_looked_in_and_how_to_give_them(fixture_dir):
    path = fixture_dir / "fcd.xml"
    path.write_text(path.read_text().replace('type="car"', 'type="ghost"'))
    with pytest.raises(ConfigError) as err:
        load_recording(path)
    message = str(err.value)
    assert "vType(s) ['ghost'] are defined nowhere" in message and str(fixture_dir / "routes.rou.xml") in message
    assert "vtypes=[...]" in message and "riskwarn replay --vtypes FILE" in message
    (fixture_dir / "routes.rou.xml").unlink()
    with pytest.raises(ConfigError, match=r"routes.rou.xml' \(missing\)"):
        load_recording(path)


def test_bad_vtype_definitions_are_refused_naming_the_vtype_file(fixture_dir):
    routes = fixture_dir / "routes.rou.xml"
    edit(routes, 'length="12.00"', 'length="-1"')
    with pytest.raises(ConfigError, match=r"routes.rou.xml': vType 'lorry': length is '-1'; expected a size > 0"):
        load_recording(fixture_dir / "fcd.xml")
    edit(routes, 'length="-1" minGap="3.00" vClass="truck"', 'vClass="lorries"')
    with pytest.raises(ConfigError, match=r"vType 'lorry': vClass 'lorries' is not one of SUMO's classes"):
        load_recording(fixture_dir / "fcd.xml")


def test_timesteps_that_are_not_one_period_apart_are_refused(fixture_dir):
    path = edit(fixture_dir / "fcd.xml", 'time="0.50"', 'time="0.55"')
    with pytest.raises(ConfigError, match=r"timesteps at time 0.40 s and 0.55 s are 0.15 s apart, the first two 0.1 s"):
        load_recording(path)
    path.write_text((SUMO / "fcd.xml").read_text().replace('time="0.50"', 'time="soon"'))
    with pytest.raises(ConfigError, match=r"timestep 6 \(after time 0.40 s\): time is 'soon'; expected a number"):
        load_recording(path)


def test_a_bad_number_names_the_file_the_vehicle_and_the_time_and_can_be_skipped(fixture_dir):
    path = edit(fixture_dir / "fcd.xml", 'x="106.00"', 'x="abc"')
    pattern = r"fcd.xml': track 1: vehicle 'ego' at time 0.30 s: attribute 'x' is 'abc'; expected a number"
    with pytest.raises(ConfigError, match=pattern):
        load_recording(path)
    recording = load_recording(path, skip_bad_tracks=True)
    assert recording.track_ids == (0, 2) and "vehicle 'ego' at time 0.30 s" in recording.skipped[1]
    path.write_text(path.read_text().replace('x="abc"', 'x="inf"'))
    with pytest.raises(ConfigError, match=r"attribute 'x' is 'inf'; expected a finite number"):
        load_recording(path)
    path.write_text(path.read_text().replace('x="inf" y="-4.80" angle="90.00"', 'x="106.00" y="-4.80"'))
    with pytest.raises(ConfigError, match=r"vehicle 'ego' at time 0.30 s: no attribute 'angle'"):
        load_recording(path)


def test_vehicle_problems_are_said_in_sumo_s_terms(fixture_dir):
    path = fixture_dir / "fcd.xml"
    original = path.read_text()
    lines = original.splitlines()
    ego_at_half = next(i for i, line in enumerate(lines) if 'id="ego" x="110.00"' in line)
    path.write_text("\n".join(lines[:ego_at_half] + lines[ego_at_half + 1 :]))
    with pytest.raises(ConfigError, match=r"vehicle 'ego' is missing from the timesteps after 0.40 s until 0.60 s"):
        load_recording(path)
    once = (
        '<vehicle id="late" x="1.00" y="-4.80" angle="90.00" type="car" speed="1.00"/>\n    </timestep>\n</fcd-export>'
    )
    path.write_text(original.replace("    </timestep>\n</fcd-export>", once))
    with pytest.raises(ConfigError, match=r"vehicle 'late' is in one timestep only \(at time 0.90 s\)"):
        load_recording(path)
    assert load_recording(path, skip_bad_tracks=True).track_ids == (0, 1, 2)
    path.write_text(
        original.replace(
            'x="118.00" y="-4.80" angle="90.00" type="car"', 'x="118.00" y="-4.80" angle="90.00" type="lorry"'
        )
    )
    with pytest.raises(ConfigError, match=r"vehicle 'ego' changes its vType from 'car' to 'lorry' at time 0.90 s"):
        load_recording(path)


def test_geo_fcd_is_refused(fixture_dir):
    path = edit(
        fixture_dir / "fcd.xml",
        '<fcd-output value="fcd.xml"/>',
        '<fcd-output value="fcd.xml"/><fcd-output.geo value="true"/>',
    )
    with pytest.raises(ConfigError, match=r"written with --fcd-output.geo: x, y are longitude and latitude"):
        load_recording(path)
    path.write_text((SUMO / "fcd.xml").read_text().replace('x="100.00" y="-4.80"', 'lon="100.00" lat="-4.80"'))
    with pytest.raises(ConfigError, match=r"--fcd-output.geo"):
        load_recording(path)


def test_vtypes_are_for_the_sumo_format_only_and_must_be_files():
    with pytest.raises(
        ConfigError,
        match=r"vtypes= is for SUMO FCD files \(format 'sumo'\) only; .*own_format.csv' is read as 'riskwarn'",
    ):
        load_recording(DATA / "own_format.csv", vtypes=SUMO / "routes.rou.xml")
    for bad, pattern in (
        ([], r"vtypes=\[\] must be a path"),
        (3, r"vtypes=3 must be"),
        ("nope.xml", r"'nope.xml' is not a file"),
    ):
        with pytest.raises(ConfigError, match=pattern):
            load_recording(SUMO / "fcd.xml", vtypes=bad)


contents = st.text(alphabet=st.sampled_from('<>/="x yidtme0.1-a\n'), max_size=300)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(cut=st.integers(0, 6000), insert=contents)
def test_mangled_fcd_gives_a_recording_or_a_config_error(tmp_path, cut, insert):
    text = (SUMO / "fcd.xml").read_text()
    path = tmp_path / "fcd.xml"
    shutil.copy(SUMO / "routes.rou.xml", tmp_path / "routes.rou.xml")
    path.write_text(text[:cut] + insert + text[cut:])
    for skip in (False, True):
        outcome(path, skip)


def outcome(path, skip):
    try:
        assert isinstance(load_recording(path, skip_bad_tracks=skip), Recording)
    except ConfigError as err:
        assert str(path) in str(err)


# -- the replay protocol and its command line: --vtypes


def test_the_replay_config_takes_vtypes_into_its_fingerprint_for_sumo_only(tmp_path):
    alone = tmp_path / "fcd.xml"
    shutil.copy(SUMO / "fcd.xml", alone)
    routes = shutil.copy(SUMO / "routes.rou.xml", tmp_path / "types.xml")
    config = RecordingReplayConfig.from_dict({"recording": str(alone), "vtypes": [str(routes)]})
    assert config.vtypes == (str(routes),) and len(config.protocol_dict()["vtypes_sha256"]) == 1
    before = config.fingerprint()
    edit(Path(routes), 'length="4.50"', 'length="4.60"')
    assert config.fingerprint() != before  # the same paths, other vTypes: other jobs
    plain = RecordingReplayConfig.from_dict({"recording": str(SUMO / "fcd.xml")})
    assert "vtypes" not in plain.protocol_dict()  # fingerprints of runs without the key stay as they were
    with pytest.raises(ConfigError, match=r"vtypes is for SUMO FCD recordings \(format 'sumo'\) only"):
        RecordingReplayConfig.from_dict({"recording": str(DATA / "own_format.csv"), "vtypes": [str(routes)]})
    with pytest.raises(ConfigError, match=r"vtypes file 'missing.xml' is not a file"):
        RecordingReplayConfig.from_dict({"recording": str(alone), "vtypes": ["missing.xml"]})


def test_riskwarn_replay_reads_sumo_fcd_with_vtypes(tmp_path, capsys):
    alone = tmp_path / "fcd.xml"
    shutil.copy(SUMO / "fcd.xml", alone)
    common = ["--backend", "serial", "--workers", "1", "--no-figures", "--quiet"]
    assert cli(["replay", str(alone), "--out", str(tmp_path / "no"), *common]) == 2
    assert re.search(r"defined nowhere.*--vtypes FILE", capsys.readouterr().err)
    assert not (tmp_path / "no").exists()  # refused before the output directory
    out = tmp_path / "replay"
    assert cli(["replay", str(alone), "--vtypes", str(SUMO / "routes.rou.xml"), "--out", str(out), *common]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["recording"]["source"] == "sumo" and len(summary["drivers"]) == 3
    assert cli(["replay", str(SUMO / "fcd.xml"), "--format", "sumo", "--out", str(tmp_path / "r2"), *common]) == 0
