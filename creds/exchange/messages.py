"""Message accounting of the exchange: what its UAVs send each other, counted and sized.

Sizes are in bytes, with the field sizes of :mod:`creds.comm` (an index is
4, a float 8, a message header 8 = sender and round). Per round:

* ``route``: a UAV whose route changed (every UAV in round 1) sends its route
  and the removal saving of each task to each neighbour: ``8 + 12 L``;
* ``offer``: on every directed link with a changed endpoint, the receiver of
  a route answers with its insertion cost of each of the sender's fires into
  its own route and into its route without each of its own fires:
  ``8 + 8 L_s (1 + L_r)``;
* ``relay``: in a round with an unassigned fire (and ``eject_chain`` enabled),
  on every directed link, the sender's best way to take each of the
  receiver's fires and pass one of its own on to another of its neighbours
  (:mod:`creds.exchange.chains`): ``8 + 16 L_r``;
* ``vacancy``: in a round in which the pairs try pair insertions (nothing
  else improves, an unassigned fire left; ``pair_insert`` enabled), every UAV
  tells each neighbour, per fire of its own, the unassigned fire it would take
  in its place and the cost (:mod:`creds.exchange.inserts`): ``8 + 12 L_s``;
* ``proposal``: a UAV's best pair move, to the partner (``40``: header, type,
  two fires, partner, count gain, figure gain), once per matching step in
  which it is free and has one;
* ``accept``: the partner's agreement to an executed pair move (``16``:
  header, proposal id, partner); each of the two partners' for an ejection
  chain;
* ``claim``: a UAV taking an unassigned fire floods its claim through its
  connected component (one message per directed link of the component,
  ``16`` each: header, fire, claimer), as CREDS' consensus would.

The planner's ``info["messages"]`` / ``info["bytes"]`` add CREDS' consensus
messages to these.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from .. import comm

IDX_BYTES, FLOAT_BYTES, HEADER_BYTES = comm.IDX_BYTES, comm.FLOAT_BYTES, comm.HEADER_BYTES
#: A proposal: header, type, two fires, partner, count gain, figure gain.
PROPOSAL_BYTES = HEADER_BYTES + 4 * IDX_BYTES + 2 * FLOAT_BYTES
#: An accept: header, proposal id, partner.
ACCEPT_BYTES = HEADER_BYTES + 2 * IDX_BYTES
#: A relay entry, per fire of the receiver: the sender's fire passed on, its receiver, the cost.
RELAY_ENTRY_BYTES = 2 * IDX_BYTES + FLOAT_BYTES
#: A vacancy entry, per fire of the sender: the unassigned fire it would take in its place, the
#: cost.
VACANCY_ENTRY_BYTES = IDX_BYTES + FLOAT_BYTES
#: A claim: header, fire, claimer.
CLAIM_BYTES = HEADER_BYTES + 2 * IDX_BYTES
#: The message kinds, in the order of ``info["exchange"]["messages_by_kind"]``.
KINDS = ("route", "offer", "relay", "vacancy", "proposal", "accept", "claim")


class Messages:
    """The exchange's messages and bytes per kind, over the links of the graph ``adj``."""

    def __init__(self, adj: npt.NDArray[np.bool_], nbrs: list[list[int]]) -> None:
        m = len(nbrs)
        self.nbrs = nbrs
        self.deg: list[int] = adj.sum(axis=1).astype(int).tolist()
        # directed links of each UAV's connected component (a claim's flood)
        self.comp_links = [0] * m
        for c in comm.components(adj):
            links = sum(self.deg[i] for i in c)
            for i in c:
                self.comp_links[i] = links
        self.count = dict.fromkeys(KINDS, 0)
        self.bytes = dict.fromkeys(KINDS, 0)

    def routes(self, changed: list[int], paths: list[list[int]]) -> None:
        """The routes (and offers answering them) of the UAVs ``changed`` (sorted) this round."""
        for i in changed:
            self.count["route"] += self.deg[i]
            self.bytes["route"] += self.deg[i] * (HEADER_BYTES
                                                  + (IDX_BYTES + FLOAT_BYTES) * len(paths[i]))
        # an offer on every directed link (s, r) with a changed endpoint: 8 + 8 L_s (1 + L_r)
        ch = set(changed)
        for s in changed:
            ls = len(paths[s])
            for r in self.nbrs[s]:
                if r < s and r in ch:
                    continue  # the link's two offers were counted from r
                lr = len(paths[r])
                self.count["offer"] += 2
                self.bytes["offer"] += 2 * HEADER_BYTES + FLOAT_BYTES * (ls * (1 + lr)
                                                                         + lr * (1 + ls))

    def relays(self, paths: list[list[int]]) -> None:
        """A round's ``relay`` messages: on every directed link, the sender's best way to take
        each of the receiver's fires and pass one of its own on to another neighbour."""
        for s in range(len(self.nbrs)):
            for r in self.nbrs[s]:
                self.count["relay"] += 1
                self.bytes["relay"] += HEADER_BYTES + RELAY_ENTRY_BYTES * len(paths[r])

    def vacancies(self, paths: list[list[int]]) -> None:
        """A round's ``vacancy`` messages: every UAV tells each neighbour, for each of its own
        fires, the unassigned fire it would take in its place and at what cost."""
        for s in range(len(self.nbrs)):
            self.count["vacancy"] += len(self.nbrs[s])
            self.bytes["vacancy"] += len(self.nbrs[s]) * (HEADER_BYTES
                                                          + VACANCY_ENTRY_BYTES * len(paths[s]))

    def proposals(self, n: int) -> None:
        """``n`` proposals of the round's matching."""
        self.count["proposal"] += n
        self.bytes["proposal"] += n * PROPOSAL_BYTES

    def accept(self) -> None:
        """A partner's agreement to an executed pair move."""
        self.count["accept"] += 1
        self.bytes["accept"] += ACCEPT_BYTES

    def claim(self, i: int) -> None:
        """UAV ``i``'s claim of an unassigned fire, flooded through its component."""
        self.count["claim"] += self.comp_links[i]
        self.bytes["claim"] += self.comp_links[i] * CLAIM_BYTES

    def info(self) -> dict[str, Any]:
        """Totals and per-kind counts, as ``info["exchange"]`` holds them."""
        return {"messages": int(sum(self.count.values())), "bytes": int(sum(self.bytes.values())),
                "messages_by_kind": self.count, "bytes_by_kind": self.bytes}


def selection(adj: npt.NDArray[np.bool_], starts: int) -> dict[str, int]:
    """The messages that pick the best of ``starts`` plans: every UAV floods its route's count
    and figure under each plan through its connected component (one message per directed
    link, ``8 + 12 starts`` bytes each), in as many rounds as the component's diameter; none
    for a single plan."""
    if starts <= 1:
        return {"messages": 0, "bytes": 0, "rounds": 0}
    deg = adj.sum(axis=1).astype(int)
    links = int(deg.sum())
    m = len(deg)
    return {"messages": m * links, "bytes": m * links * (HEADER_BYTES
                                                         + starts * (IDX_BYTES + FLOAT_BYTES)),
            "rounds": _diameter(adj)}


def _diameter(adj: npt.NDArray[np.bool_]) -> int:
    """Largest hop distance between two UAVs of the same connected component (breadth-first
    from every UAV; 1 for a complete graph of two UAVs or more)."""
    m = len(adj)
    if m > 1 and comm.is_complete(adj):
        return 1
    nbrs = [np.flatnonzero(adj[i]).tolist() for i in range(m)]
    best = 0
    for s in range(m):
        dist = {s: 0}
        frontier = [s]
        while frontier:
            nxt = []
            for u in frontier:
                for w in nbrs[u]:
                    if w not in dist:
                        dist[w] = dist[u] + 1
                        nxt.append(w)
            frontier = nxt
        best = max(best, max(dist.values()))
    return best
