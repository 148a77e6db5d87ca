"""SUMO road networks from code: plain-XML nodes and edges written by the project, built by ``netconvert``.

A :class:`Network` is a list of :class:`Node` and :class:`Edge` (with optional ``shape`` polylines for
curves); :func:`build_network` writes them as SUMO's plain XML (``.nod.xml``, ``.edg.xml``) into a temporary
directory and runs ``netconvert`` into one ``.net.xml``. No network file is shipped.
"""

from __future__ import annotations

import dataclasses
import subprocess
import tempfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

from riskwarn_env.sumo.installation import binary
from riskwarn_env.validation import ConfigError

__all__ = ["NODE_TYPES", "Edge", "Network", "Node", "build_network"]

NODE_TYPES = ("priority", "allway_stop", "priority_stop", "right_before_left", "dead_end")
"""The netconvert junction types the scenarios use."""
NETCONVERT_TIMEOUT_S = 120.0


@dataclasses.dataclass(frozen=True)
class Node:
    """A junction or road end at (``x_m``, ``y_m``) of junction ``type`` (one of :data:`NODE_TYPES`)."""

    id: str
    x_m: float
    y_m: float
    type: str = "priority"

    def xml(self) -> str:
        """The node's plain-XML element."""
        return f'<node id={quoteattr(self.id)} x="{self.x_m:.3f}" y="{self.y_m:.3f}" type="{self.type}"/>'


@dataclasses.dataclass(frozen=True)
class Edge:
    """A road from node ``start`` to node ``end`` with ``lanes`` lanes at ``speed_mps``; ``shape``: its polyline."""

    id: str
    start: str
    end: str
    lanes: int = 1
    speed_mps: float = 13.89
    priority: int = 1
    shape: tuple[tuple[float, float], ...] = ()

    def xml(self) -> str:
        """The edge's plain-XML element."""
        shape = " ".join(f"{x:.3f},{y:.3f}" for x, y in self.shape)
        extra = f' shape="{shape}"' if shape else ""
        return (
            f"<edge id={quoteattr(self.id)} from={quoteattr(self.start)} to={quoteattr(self.end)} "
            f'numLanes="{self.lanes}" speed="{self.speed_mps:.3f}" priority="{self.priority}"{extra}/>'
        )


@dataclasses.dataclass(frozen=True)
class Network:
    """Nodes and edges; ``speed_limit_mps`` is the highest edge speed."""

    nodes: tuple[Node, ...]
    edges: tuple[Edge, ...]

    def __post_init__(self) -> None:
        """Every edge joins two of the nodes; ids are unique; node types are known."""
        ids = [node.id for node in self.nodes]
        if len(set(ids)) != len(ids) or len({e.id for e in self.edges}) != len(self.edges):
            raise ConfigError("a network's node ids and edge ids must be unique")
        for node in self.nodes:
            if node.type not in NODE_TYPES:
                raise ConfigError(f"node {node.id!r}: type={node.type!r}; allowed: {list(NODE_TYPES)}")
        for edge in self.edges:
            if edge.start not in ids or edge.end not in ids:
                raise ConfigError(f"edge {edge.id!r} joins {edge.start!r} and {edge.end!r}, not both nodes")

    @property
    def speed_limit_mps(self) -> float:
        """The highest edge speed [m/s]."""
        return max(edge.speed_mps for edge in self.edges)


def _write_plain(network: Network, directory: Path) -> tuple[Path, Path]:
    nodes, edges = directory / "network.nod.xml", directory / "network.edg.xml"
    nodes.write_text("<nodes>\n" + "\n".join(n.xml() for n in network.nodes) + "\n</nodes>\n", encoding="utf-8")
    edges.write_text("<edges>\n" + "\n".join(e.xml() for e in network.edges) + "\n</edges>\n", encoding="utf-8")
    return nodes, edges


def build_network(network: Network, net_path: str | Path) -> Path:
    """Write ``network`` as plain XML in a temporary directory and ``netconvert`` it into ``net_path``.

    Raises:
        SumoMissing: no ``netconvert``.
        ConfigError: netconvert failed (its last lines in the message).
    """
    net_path = Path(net_path)
    with tempfile.TemporaryDirectory(prefix="riskwarn-net-") as tmp:
        nodes, edges = _write_plain(network, Path(tmp))
        command = [
            binary("netconvert"),
            "--node-files", str(nodes), "--edge-files", str(edges), "--output-file", str(net_path),
            "--no-turnarounds", "true", "--offset.disable-normalization", "true",
            "--junctions.corner-detail", "5", "--no-warnings", "true", "--xml-validation", "never",
        ]  # fmt: skip
        try:
            done = subprocess.run(command, capture_output=True, text=True, timeout=NETCONVERT_TIMEOUT_S, check=False)
        except subprocess.TimeoutExpired:
            raise ConfigError(f"netconvert took longer than {NETCONVERT_TIMEOUT_S:g} s") from None
    if done.returncode != 0 or not net_path.is_file():
        tail = " | ".join((done.stderr or done.stdout).strip().splitlines()[-3:])
        raise ConfigError(f"netconvert failed (exit {done.returncode}): {tail}")
    return net_path
