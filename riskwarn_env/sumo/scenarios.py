"""The SUMO scenarios, built from code: a road network, routes, each vehicle's departure and scripted events.

- ``following``: a straight two-lane road; every vehicle starts at t = 0 in a dense platoon (time gaps drawn
  per vehicle); scripted *lead-vehicle events* (a vehicle brakes hard, then drives on) and *cut-ins* (a vehicle
  changes into the other lane just ahead of a follower, ignoring the gap) — the following family's events.
- ``crossing``: an unsignalised four-arm crossing with a major road (east–west, right of way) and a minor one
  that yields, like the intersection family; vehicles arrive from every arm over the run and go straight,
  left or right.
- ``all-way-stop``: the same crossing as an all-way stop: every vehicle stops, queues form under dense demand.
- ``stop-and-go``: a one-lane ring road filled above its capacity (Sugiyama et al., New J. Phys. 10, 2008:
  22 cars on 230 m made a jam wave), with scripted hard brakes as perturbations: stop-and-go waves.

Every draw comes from the run's seeded generator (:class:`numpy.random.Generator`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from riskwarn_env.sumo.network import Edge, Network, Node

__all__ = ["SCENARIOS", "Departure", "Event", "Plan", "plan_scenario"]

HIGHWAY_SPEED_MPS = 30.0
"""The following road's speed limit [m/s] (108 km/h)."""
URBAN_SPEED_MPS = 13.89
"""The crossings' and the ring's speed limit [m/s] (50 km/h)."""
ARM_LENGTH_M = 200.0
"""Length of each arm of a crossing [m] (beyond the replay's 120 m scene radius)."""
RING_SPACING_M = 15.0
"""Ring length per vehicle [m] (Sugiyama et al. 2008: 22 cars on 230 m, 10.5 m each; 15 m keeps the default
populations slow and dense without a standstill; IDM drivers with accel below 1 m/s² make waves)."""
ALL_WAY_HEADWAY_S = 2.5
"""Mean time between arrivals at the all-way stop [s]: 1440 vehicles/h from four arms, dense for a single-lane
all-way stop [choice] (SUMO's stops are brief and lets non-conflicting movements go together, so its queues
stay short: ``docs/sumo.md``)."""
LANE_WIDTH_M = 3.2
"""SUMO's default lane width [m]."""


@dataclasses.dataclass(frozen=True)
class Departure:
    """When and where vehicle ``vehicle_id`` (with vType ``vtype_id``) enters: SUMO's ``<vehicle>`` attributes."""

    vehicle_id: str
    vtype_id: str
    route_id: str
    depart_s: float
    lane: str = "best"
    position: str = "base"
    speed: str = "max"

    def xml(self) -> str:
        """The ``<vehicle>`` element."""
        return (
            f'<vehicle id="{self.vehicle_id}" type="{self.vtype_id}" route="{self.route_id}" '
            f'depart="{self.depart_s:.2f}" departLane="{self.lane}" departPos="{self.position}" '
            f'departSpeed="{self.speed}"/>'
        )


@dataclasses.dataclass(frozen=True)
class Event:
    """A scripted event at ``time_s``: ``kind`` ``brake`` (at ``value`` m/s² for ``duration_s``) or ``cut_in``.

    The vehicle is chosen when the event happens (:mod:`riskwarn_env.sumo.simulation`), by ``pick`` ∈ [0, 1)
    among the candidates present then, so that the choice is seeded and needs no knowledge of the future.
    """

    time_s: float
    kind: str
    pick: float
    value: float = 0.0
    duration_s: float = 0.0


@dataclasses.dataclass(frozen=True)
class Plan:
    """Everything SUMO needs for one scenario run besides the drivers' vTypes."""

    scenario: str
    network: Network
    routes: dict[str, tuple[str, ...]]
    departures: tuple[Departure, ...]
    events: tuple[Event, ...]
    route_repeat: int = 0

    def routes_xml(self) -> str:
        """The ``<route>`` elements."""
        repeat = f' repeat="{self.route_repeat}"' if self.route_repeat else ""
        return "\n".join(f'    <route id="{r}" edges="{" ".join(e)}"{repeat}/>' for r, e in self.routes.items())


def _brakes(rng: np.random.Generator, seconds: float, mean_interval_s: float, start_s: float) -> list[Event]:
    """Hard brakes as a Poisson process: 4–7 m/s² for long enough to lose 8–20 m/s (capped by the speed)."""
    times, t = [], start_s
    while True:
        t += rng.exponential(mean_interval_s)
        if t >= seconds - 5.0:
            break
        times.append(t)
    decel = rng.uniform(4.0, 7.0, len(times))
    drop = rng.uniform(8.0, 20.0, len(times))
    pick = rng.uniform(0.0, 1.0, len(times))
    return [
        Event(float(t), "brake", float(p), -float(a), float(d / a))
        for t, p, a, d in zip(times, pick, decel, drop, strict=True)
    ]


def _following(rng: np.random.Generator, vehicles: int, seconds: float, vtypes: list[str]) -> Plan:
    length_m = 1000.0 + 35.0 * seconds
    network = Network(
        (Node("start", 0.0, 0.0, "dead_end"), Node("end", length_m, 0.0, "dead_end")),
        (Edge("road", "start", "end", lanes=2, speed_mps=HIGHWAY_SPEED_MPS),),
    )
    lanes = rng.integers(0, 2, vehicles)
    gap_m = rng.uniform(0.8, 3.0, vehicles) * 25.0 + 7.0  # 0.8–3 s at 25 m/s behind the one ahead in its lane
    position = np.zeros(vehicles)
    for lane in (0, 1):
        ahead = np.flatnonzero(lanes == lane)[::-1]  # the first vehicle of a lane is furthest ahead
        if ahead.size:
            position[ahead] = np.cumsum(gap_m[ahead]) - gap_m[ahead][0]
    position = position.max() - position + 10.0
    departures = tuple(
        Departure(f"veh{k}", vtypes[k], "road", 0.0, str(int(lanes[k])), f"{position[k]:.2f}", "max")
        for k in range(vehicles)
    )
    events = _brakes(rng, seconds, 20.0, 5.0)
    cut_times = np.sort(rng.uniform(10.0, max(seconds - 5.0, 10.0), max(int(seconds // 30), 1)))
    events += [Event(float(t), "cut_in", float(rng.uniform()), 0.0, 3.0) for t in cut_times]
    events.sort(key=lambda e: e.time_s)
    return Plan("following", network, {"road": ("road",)}, departures, tuple(events))


def _crossing_network(junction: str) -> tuple[Network, dict[str, tuple[str, ...]]]:
    arms = {"west": (-1.0, 0.0), "east": (1.0, 0.0), "south": (0.0, -1.0), "north": (0.0, 1.0)}
    nodes = [Node("centre", 0.0, 0.0, junction)]
    edges = []
    for name, (dx, dy) in arms.items():
        nodes.append(Node(name, dx * ARM_LENGTH_M, dy * ARM_LENGTH_M, "dead_end"))
        priority = 2 if name in ("west", "east") else 1
        edges.append(Edge(f"{name}_in", name, "centre", 1, URBAN_SPEED_MPS, priority))
        edges.append(Edge(f"{name}_out", "centre", name, 1, URBAN_SPEED_MPS, priority))
    routes = {f"{a}_{b}": (f"{a}_in", f"{b}_out") for a in arms for b in arms if a != b}
    return Network(tuple(nodes), tuple(edges)), routes


def _crossings(junction: str) -> Callable[[np.random.Generator, int, float, list[str]], Plan]:
    def plan(rng: np.random.Generator, vehicles: int, seconds: float, vtypes: list[str]) -> Plan:
        network, routes = _crossing_network(junction)
        names = sorted(routes)
        window_s = max(seconds - 40.0, 1.0)
        if junction == "allway_stop":  # dense: arrivals at 1 per ALL_WAY_HEADWAY_S, above the stop's capacity
            window_s = min(window_s, vehicles * ALL_WAY_HEADWAY_S)
        depart = np.sort(rng.uniform(0.0, window_s, vehicles))
        route = rng.integers(0, len(names), vehicles)
        departures = tuple(Departure(f"veh{k}", vtypes[k], names[route[k]], float(depart[k])) for k in range(vehicles))
        return Plan("crossing" if junction == "priority" else "all-way-stop", network, routes, departures, ())

    return plan


def _ring(rng: np.random.Generator, vehicles: int, seconds: float, vtypes: list[str]) -> Plan:
    circumference_m = max(vehicles * RING_SPACING_M, 100.0)
    radius_m = circumference_m / (2.0 * math.pi)
    angles = np.linspace(0.0, 2.0 * math.pi, 5)
    nodes = tuple(Node(f"n{i}", radius_m * math.cos(a), radius_m * math.sin(a)) for i, a in enumerate(angles[:4]))
    edges = []
    for i in range(4):
        arc = np.linspace(angles[i], angles[i + 1], 17)
        shape = tuple((radius_m * math.cos(a), radius_m * math.sin(a)) for a in arc)
        edges.append(Edge(f"ring{i}", f"n{i}", f"n{(i + 1) % 4}", 1, URBAN_SPEED_MPS, 1, shape))
    routes = {f"from{i}": tuple(f"ring{(i + j) % 4}" for j in range(4)) for i in range(4)}
    quarter_m = circumference_m / 4.0
    offsets = np.arange(vehicles) * circumference_m / vehicles
    departures = tuple(
        Departure(f"veh{k}", vtypes[k], f"from{int(o // quarter_m) % 4}", 0.0, "0", f"{o % quarter_m:.2f}", "0")
        for k, o in enumerate(offsets)
    )
    repeat = int(seconds * URBAN_SPEED_MPS / circumference_m) + 2
    events = tuple(_brakes(rng, seconds, 15.0, 20.0))
    return Plan("stop-and-go", Network(nodes, tuple(edges)), routes, departures, events, repeat)


SCENARIOS: dict[str, Callable[[np.random.Generator, int, float, list[str]], Plan]] = {
    "following": _following,
    "crossing": _crossings("priority"),
    "all-way-stop": _crossings("allway_stop"),
    "stop-and-go": _ring,
}
"""The scenario names -> their planners ``(rng, vehicles, seconds, vtype ids) -> Plan``."""


def plan_scenario(name: str, rng: np.random.Generator, vehicles: int, seconds: float, vtypes: list[str]) -> Plan:
    """The :class:`Plan` of scenario ``name`` (one of :data:`SCENARIOS`)."""
    return SCENARIOS[name](rng, vehicles, seconds, vtypes)
