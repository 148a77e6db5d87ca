"""The readers on hand-written fixtures (tests/recordings/data): highD's conversion by hand-computed numbers,
INTERACTION as given, the own format, its exact round trip, format detection and the atomic write."""

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from riskwarn_env import ConfigError
from riskwarn_env.recordings import Recording, Track, detect_format, load_recording, save_recording

DATA = Path(__file__).parent / "data"
HIGHD = ("01_tracks.csv", "01_tracksMeta.csv", "01_recordingMeta.csv")


@pytest.fixture
def highd_dir(tmp_path):
    for name in HIGHD:
        shutil.copy(DATA / name, tmp_path / name)
    return tmp_path


def same_recording(a: Recording, b: Recording) -> None:
    """Every field but the path equal, arrays bit for bit."""
    for name in ("track_id", "track_start", "t_s", "x_m", "y_m", "vx_mps", "vy_mps", "heading_rad", "length_m"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), name
    assert a.width_m.tobytes() == b.width_m.tobytes()
    assert (a.agent_type, a.frame_rate_hz, a.source) == (b.agent_type, b.frame_rate_hz, b.source)
    assert a.metadata == b.metadata and a.skipped == b.skipped


# -- highD: corner -> centre, image y down -> right-handed y up, heading from the velocity


def test_highd_vehicle_in_the_upper_lanes_drives_towards_minus_x_with_heading_pi():
    recording = load_recording(DATA / "01_tracks.csv")
    assert recording.source == "highd" and recording.frame_rate_hz == 25.0 and recording.track_ids == (1, 2, 3)
    car = recording.track(1)  # drivingDirection 1; box corner (300.00, 10.00), box 4.04 x 1.92, xVelocity -30
    np.testing.assert_allclose(car.t_s, [0.0, 0.04, 0.08, 0.12], atol=1e-12)  # (frame - 1) / 25
    np.testing.assert_allclose(car.x_m, [302.02, 300.82, 299.62, 298.42], atol=1e-9)  # x + width / 2
    np.testing.assert_allclose(car.y_m, [-10.96, -10.96, -10.98, -11.00], atol=1e-9)  # -(y + height / 2)
    np.testing.assert_allclose(car.vx_mps, -30.0)
    np.testing.assert_allclose(car.vy_mps, [0.0, 0.0, -0.5, -0.5])  # yVelocity 0.5 (down in the image)
    assert car.heading_rad[0] == car.heading_rad[1] == math.pi  # (-π, π]: towards −x is +π
    np.testing.assert_allclose(car.heading_rad[2:], math.atan2(-0.5, -30.0))  # -π + 0.01667: turning right
    assert (car.length_m, car.width_m, car.agent_type) == (4.04, 1.92, "car")  # highD width = length


def test_highd_vehicle_in_the_lower_lanes_drives_towards_plus_x_with_heading_zero():
    truck = load_recording(DATA / "01_tracks.csv").track(2)
    np.testing.assert_allclose(truck.t_s, [0.04, 0.08, 0.12, 0.16], atol=1e-12)
    np.testing.assert_allclose(truck.x_m, [57.6, 58.4, 59.2, 60.0], atol=1e-9)  # 50.00 + 15.20 / 2, ...
    np.testing.assert_allclose(truck.y_m, -25.25, atol=1e-9)  # -(24.00 + 2.50 / 2)
    assert truck.heading_rad.tolist() == [0.0] * 4 and truck.vx_mps.tolist() == [20.0] * 4
    assert (truck.length_m, truck.width_m, truck.agent_type) == (15.2, 2.5, "truck")


def test_highd_standing_vehicle_takes_its_driving_directions_heading():
    standing = load_recording(DATA / "01_tracks.csv").track(3)  # never moves, drivingDirection 1
    assert standing.heading_rad.tolist() == [math.pi] * 3
    np.testing.assert_allclose(standing.x_m, 152.25) and np.testing.assert_allclose(standing.y_m, -14.95)


def test_highd_metadata_speed_limit_and_lane_markings_in_the_right_handed_frame(highd_dir):
    metadata = load_recording(highd_dir / "01_tracks.csv").metadata
    assert metadata["speed_limit_mps"] is None  # speedLimit -1: none
    assert metadata["upper_lane_markings_y_m"] == [-8.51, -12.59, -16.43]
    assert metadata["lower_lane_markings_y_m"] == [-21.0, -24.96, -28.8]
    assert (metadata["recording_id"], metadata["location_id"], metadata["weekday"]) == (1, 2, "Tue")
    meta = highd_dir / "01_recordingMeta.csv"
    meta.write_text(meta.read_text().replace(",-1.00,", ",33.33,"))
    assert load_recording(highd_dir / "01_tracks.csv").metadata["speed_limit_mps"] == 33.33


def test_highd_heading_holds_through_a_stop(highd_dir):
    tracks = highd_dir / "01_tracks.csv"
    lines = tracks.read_text().splitlines()
    lines[3] = lines[3].replace("297.60,10.02", "298.80,10.00").replace("-30.00,0.50", "0.00,0.00", 1)
    lines[4] = lines[4].replace("296.40", "297.60")  # standing at frame 3, then on again
    tracks.write_text("\n".join(lines) + "\n")
    car = load_recording(tracks).track(1)
    assert car.vx_mps[2] == 0.0 and car.heading_rad[2] == math.pi  # the last moving heading, not atan2(0, 0) = 0


# -- INTERACTION: taken over as given


def test_interaction_tracks_are_read_as_given():
    recording = load_recording(DATA / "vehicle_tracks_000.csv")
    assert recording.source == "interaction" and recording.frame_rate_hz == 10.0
    assert recording.track_ids == (1, 2, 3) and recording.agent_type == ("car", "car", "truck")
    turning = recording.track(2)
    np.testing.assert_allclose(turning.t_s, [0.2, 0.3, 0.4, 0.5])  # timestamp_ms / 1000
    assert turning.y_m.tolist() == [940.0, 940.5, 941.0, 941.5] and turning.heading_rad.tolist() == [1.571] * 4
    assert (turning.length_m, turning.width_m) == (4.8, 2.0)
    assert recording.metadata["scenario"] == "data" and recording.metadata["file"] == "vehicle_tracks_000.csv"
    states = recording.at(0.25)
    assert states.track_id.tolist() == [1, 2, 3]
    np.testing.assert_allclose(states.x_m, [1001.5, 1010.0, 1048.8])


def test_rows_ordered_by_frame_instead_of_by_track_read_the_same(tmp_path):
    header, *rows = (DATA / "vehicle_tracks_000.csv").read_text().splitlines()
    by_frame = sorted(rows, key=lambda row: (int(row.split(",")[1]), -int(row.split(",")[0])))
    (tmp_path / "data").mkdir()
    path = tmp_path / "data" / "vehicle_tracks_000.csv"  # the same scenario name (the directory's)
    path.write_text("\n".join([header, *by_frame]) + "\n")
    same_recording(load_recording(path), load_recording(DATA / "vehicle_tracks_000.csv"))


def test_interaction_pedestrian_files_are_refused_and_say_why(tmp_path):
    path = tmp_path / "pedestrian_tracks_000.csv"
    path.write_text("track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy\nP1,1,100,pedestrian,1.0,2.0,1.0,0.0\n")
    for fmt in (None, "interaction"):
        with pytest.raises(ConfigError, match=r"pedestrian_tracks_000.csv.*not read: they have no psi_rad"):
            load_recording(path, format=fmt)


# -- the own format


def test_own_format_file_is_read_as_written():
    recording = load_recording(DATA / "own_format.csv")
    assert recording.source == "riskwarn" and recording.frame_rate_hz == 20.0
    assert recording.metadata == {"note": "hand-written fixture"} and recording.track_ids == (5, 7)
    moto = recording.track(7)
    assert moto.agent_type == "motorcycle" and moto.heading_rad.tolist() == [-math.pi / 2] * 2
    assert moto.y_m.tolist() == [3.5, 3.3]


@pytest.mark.parametrize("name", ["01_tracks.csv", "vehicle_tracks_000.csv", "own_format.csv", "sumo/fcd.xml"])
def test_save_then_load_round_trips_exactly(name, tmp_path):
    recording = load_recording(DATA / name)
    again = load_recording(save_recording(recording, tmp_path / "saved.csv"))
    same_recording(recording, again)
    assert again.path == tmp_path / "saved.csv" and detect_format(again.path) == "riskwarn"
    once_more = load_recording(save_recording(again, tmp_path / "again.csv"))
    assert (tmp_path / "saved.csv").read_bytes() == (tmp_path / "again.csv").read_bytes()
    same_recording(recording, once_more)


def test_round_trip_keeps_awkward_floats_skipped_tracks_and_unusual_text(tmp_path, rng):
    n = 50
    t = 1e3 + np.arange(n) / 30.0  # 30 Hz: periods with no short decimal
    x = np.cumsum(rng.uniform(0.2, 0.4, n)) + 0.1  # ~9 m/s
    track = Track(
        track_id=-3,
        t_s=t,
        x_m=x,
        y_m=rng.normal(0.0, 1e-7, n),
        vx_mps=np.gradient(x, t),
        vy_mps=rng.normal(0.0, 1e-300, n),
        heading_rad=rng.uniform(-math.pi, math.pi, n),
        length_m=4.123456789012345,
        width_m=1.0 / 3.0,
        agent_type='van, "quoted" ünïcode',
    )
    recording = Recording.from_tracks(
        [track],
        frame_rate_hz=30.0,
        source="highd",
        metadata={"nested": {"a": [1, 2.5, None]}, "text": "line\nbreak"},
        skipped={12: "line 7: column 'x' is 'abc'; expected a number"},
    )
    again = load_recording(save_recording(recording, tmp_path / "r.csv"))
    same_recording(recording, again)
    assert again.skipped == {12: "line 7: column 'x' is 'abc'; expected a number"}


def test_a_failed_save_leaves_the_earlier_file_and_no_temporary(tmp_path, monkeypatch):
    target = save_recording(load_recording(DATA / "own_format.csv"), tmp_path / "r.csv")
    before = target.read_bytes()

    def fail(_fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("riskwarn_env.recordings.native.os.fsync", fail)
    with pytest.raises(ConfigError, match=r"cannot write .*r\.csv.*No space left"):
        save_recording(load_recording(DATA / "vehicle_tracks_000.csv"), target)
    assert target.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["r.csv"]


def test_save_refuses_what_is_no_recording_and_names_an_unwritable_path(tmp_path):
    with pytest.raises(ConfigError, match="needs a Recording"):
        save_recording({"t_s": [0.0]}, tmp_path / "r.csv")
    with pytest.raises(ConfigError, match=r"cannot write .*nowhere"):
        save_recording(load_recording(DATA / "own_format.csv"), tmp_path / "nowhere" / "r.csv")


# -- format detection


@pytest.mark.parametrize(
    ("name", "fmt"),
    [
        ("01_tracks.csv", "highd"),
        ("vehicle_tracks_000.csv", "interaction"),
        ("own_format.csv", "riskwarn"),
        ("sumo/fcd.xml", "sumo"),  # read only: its round trip is through the own format (above)
    ],
)
def test_the_format_is_read_from_the_file(name, fmt):
    assert detect_format(DATA / name) == fmt
    assert load_recording(DATA / name).source == fmt
    assert load_recording(DATA / name, format=fmt).track_ids == load_recording(DATA / name).track_ids


def test_detection_names_what_it_expected(tmp_path):
    path = tmp_path / "x.csv"
    path.write_text("a,b,c\n1,2,3\n")
    with pytest.raises(ConfigError, match=r"x\.csv.*cannot tell the format.*pass format="):
        load_recording(path)
    with pytest.raises(ConfigError, match=r"highD meta file; load the recording's XX_tracks.csv"):
        load_recording(DATA / "01_tracksMeta.csv")


def test_a_format_that_does_not_fit_the_file_names_the_missing_columns():
    with pytest.raises(
        ConfigError, match=r"vehicle_tracks_000.csv', line 1: the first line is 'track_id.*not the marker"
    ):
        load_recording(DATA / "vehicle_tracks_000.csv", format="riskwarn")
    with pytest.raises(ConfigError, match=r"must be named XX_tracks.csv"):
        load_recording(DATA / "vehicle_tracks_000.csv", format="highd")
    with pytest.raises(
        ConfigError, match=r"missing column\(s\) \['track_id', 'frame_id', 'timestamp_ms', 'agent_type', 'vx'"
    ):
        load_recording(DATA / "01_tracks.csv", format="interaction")


def test_bad_arguments_are_config_errors():
    with pytest.raises(ConfigError, match="format='csv' is not allowed"):
        load_recording(DATA / "own_format.csv", format="csv")
    with pytest.raises(ConfigError, match="skip_bad_tracks"):
        load_recording(DATA / "own_format.csv", skip_bad_tracks="yes")
    with pytest.raises(ConfigError, match="must be a file path"):
        load_recording(42)
    with pytest.raises(ConfigError, match=r"nope\.csv.*cannot read the file"):
        load_recording(DATA / "nope.csv")
    with pytest.raises(ConfigError, match=r"cannot read the file"):
        load_recording(DATA)
