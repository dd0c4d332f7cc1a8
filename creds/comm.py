"""Communication graphs between UAVs for the consensus phase.

Graphs are :mod:`networkx` graphs whose nodes are the UAV indices ``0..m-1``
(or the UAV ids of the instance). The consensus works on the boolean
adjacency matrix returned by :func:`adjacency`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:  # networkx is imported where a graph is built: planning on the
    import networkx as nx  # complete graph (the default) does not pay for its import

BoolArray = npt.NDArray[np.bool_]

#: Sizes (bytes) of message fields, for every decentralized method's message count:
#: an index (UAV or fire), a float (bid, cost, time), a header (sender and round).
IDX_BYTES, FLOAT_BYTES, HEADER_BYTES = 4, 8, 8


def beliefs_message_bytes(n_fires: int, n_uavs: int, rules: str) -> int:
    """Size of one consensus message: the sender's row of bids and winners (and timestamps).

    ``HEADER + n (FLOAT + IDX)``, plus ``m FLOAT`` timestamps under the
    ``cbba`` rules.
    """
    size = HEADER_BYTES + n_fires * (FLOAT_BYTES + IDX_BYTES)
    return size + (n_uavs * FLOAT_BYTES if rules == "cbba" else 0)


def complete(m: int) -> nx.Graph:
    """Every UAV talks to every other (the paper's setting)."""
    import networkx as nx

    return nx.complete_graph(m)


def line(m: int) -> nx.Graph:
    """UAV ``k`` talks to ``k - 1`` and ``k + 1`` (diameter ``m - 1``)."""
    import networkx as nx

    return nx.path_graph(m)


def ring(m: int) -> nx.Graph:
    """A line closed into a cycle."""
    import networkx as nx

    return nx.cycle_graph(m)


#: Graphs a method option may name (``--option graph=line``): the builders above.
GRAPH_NAMES = ("complete", "line", "ring")


def named(name: str, m: int) -> nx.Graph | None:
    """The graph called ``name`` (:data:`GRAPH_NAMES`) on ``m`` UAVs; ``None`` for complete.

    ``None`` is the planners' own default (every pair linked), so ``graph=complete``
    plans exactly as no graph option does.

    Raises
    ------
    ValueError
        An unknown name (the message lists the valid ones).
    """
    if name not in GRAPH_NAMES:
        raise ValueError(f"graph must be one of {', '.join(GRAPH_NAMES)} (or a networkx graph "
                         f"from Python), got {name!r}")
    return None if name == "complete" else (line(m) if name == "line" else ring(m))


def with_named_graph(options: dict[str, Any], m: int) -> tuple[dict[str, Any], str | None]:
    """``options`` with a graph given by name replaced by the graph itself, and that name."""
    name = options.get("graph")
    if not isinstance(name, str):
        return options, None
    return {**options, "graph": named(name, m)}, name


def range_limited(positions: npt.ArrayLike, comm_range: float) -> nx.Graph:
    """UAVs within ``comm_range`` metres of each other communicate.

    Raises
    ------
    ValueError
        If ``comm_range`` is negative or not finite.
    """
    import networkx as nx

    if not np.isfinite(comm_range) or comm_range < 0:
        raise ValueError(f"comm_range must be a finite non-negative number, got {comm_range!r}")
    pos = np.asarray(positions, dtype=float).reshape(-1, 2)
    m = len(pos)
    g = nx.empty_graph(m)
    d = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=-1)
    ii, kk = np.nonzero(np.triu(d <= comm_range, k=1))
    g.add_edges_from(zip(ii.tolist(), kk.tolist(), strict=True))
    return g


def random_geometric(m: int, radius: float, seed: int = 0, *, connected: bool = True,
                     max_tries: int = 1000) -> nx.Graph:
    """A random geometric graph on the unit square; with ``connected``, redrawn until connected.

    Raises
    ------
    ValueError
        If no connected graph was drawn in ``max_tries`` attempts.
    """
    import networkx as nx

    rng = np.random.default_rng(seed)
    for _ in range(max_tries):
        g = range_limited(rng.uniform(0.0, 1.0, size=(m, 2)), radius)
        if not connected or m <= 1 or nx.is_connected(g):
            return g
    raise ValueError(f"no connected random geometric graph with m={m}, radius={radius}")


def adjacency(graph: nx.Graph | None, m: int, uav_ids: Sequence[str] | None = None) -> BoolArray:
    """Boolean ``(m, m)`` adjacency (no self loops) of ``graph``; complete if ``None``.

    Nodes may be UAV indices or UAV ids.

    Raises
    ------
    ValueError
        If a node is neither a UAV index nor a UAV id, or a UAV is missing.
    """
    adj = np.zeros((m, m), dtype=bool)
    if graph is None:
        adj[:] = True
        np.fill_diagonal(adj, False)
        return adj
    ids = {u: k for k, u in enumerate(uav_ids or ())}

    def idx(node: object) -> int:
        if isinstance(node, (int, np.integer)) and 0 <= int(node) < m:
            return int(node)
        if node in ids:
            return ids[node]  # type: ignore[index]
        raise ValueError(f"graph node {node!r} is not a UAV index (0..{m - 1}) or UAV id")

    nodes = {idx(v) for v in graph.nodes}
    if len(nodes) != m:
        missing = sorted(set(range(m)) - nodes)
        raise ValueError(f"graph must have one node per UAV; missing {missing}")
    for a, b in graph.edges:
        ia, ib = idx(a), idx(b)
        if ia != ib:
            adj[ia, ib] = adj[ib, ia] = True
    return adj


def is_complete(adj: BoolArray) -> bool:
    """Whether every pair of distinct UAVs is adjacent."""
    m = len(adj)
    return bool(adj.sum() == m * (m - 1))


def components(adj: BoolArray) -> list[list[int]]:
    """Connected components (sorted lists of UAV indices), in order of their smallest UAV."""
    m = len(adj)
    if m and is_complete(adj):
        return [list(range(m))]
    seen = np.zeros(m, dtype=bool)
    out: list[list[int]] = []
    for s in range(m):
        if seen[s]:
            continue
        stack, comp = [s], []
        seen[s] = True
        while stack:
            u = stack.pop()
            comp.append(u)
            for w in np.flatnonzero(adj[u] & ~seen):
                seen[w] = True
                stack.append(int(w))
        out.append(sorted(comp))
    return out


def diameter(adj: BoolArray) -> int:
    """Largest hop distance between two UAVs of the same connected component (0 for one UAV)."""
    import networkx as nx

    g = nx.from_numpy_array(np.asarray(adj, dtype=int))
    return max((nx.diameter(g.subgraph(c)) for c in nx.connected_components(g) if len(c) > 1),
               default=0)
