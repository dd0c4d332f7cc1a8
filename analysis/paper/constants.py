"""The study's fixed settings shared by its sections: teams, observabilities, methods, the paper's numbers."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

#: Runs per cell of the paper's Monte-Carlo study (the two-sample tests' second sample).
PAPER_RUNS = 100

TEAMS = ("homogeneous", "heterogeneous")
#: The paper's two observabilities; PO is the paper's per-UAV ``D_i`` (own detections only).
OBS = {"FO": "full", "PO": "partial"}
#: PO with detections relayed hop by hop over the range-limited graph (and the planners'
#: consensus on that graph): the option beside the paper's definition.
RANGE = "POR"
#: PO with every detection flooded at once to the whole team (``sharing="graph"`` on the
#: complete graph): kept small, to show what D_i changes.
SHARED = "POG"
OBS_ORDER = ("FO", "PO", RANGE, SHARED)
#: Communication range (m) and relay hop time (s) of the range-limited study.
COMM_RANGE = 500.0
HOP_DT = 1.0
#: Mission settings per observability label (:func:`creds.mission.simulate` keywords).
MISSION: dict[str, dict[str, Any]] = {"FO": {"report_messages": True},
                                      "PO": {"sharing": "none", "report_messages": True},
                                      RANGE: {"sharing": "hops", "comm_range": COMM_RANGE,
                                              "hop_dt": HOP_DT, "report_messages": True},
                                      SHARED: {"sharing": "graph", "report_messages": True}}
FIRES = (15, 20, 25)
METHODS = ("baseline", "creds")
#: Fire-centre sets of the main FO/PO cells of the paper's two methods: PO success at 25
#: fires ranges over about 25 points from one set to another (docs/paper_scenario.md), and the
#: paper's own set is unknown, so one set cannot be compared with the paper. Set 0 is the
#: first (the peers and the other parts run on it alone); 1 is the scalability study's and
#: 11-13 the calibration's.
STUDY_SETS = (0, 2, 3, 4)
#: Beside the paper's two (the reproduction): the toolkit's decentralized improvement of
#: CREDS (docs/planner.md, "creds-exchange").
EXCHANGE = "creds-exchange"
#: The field's standard decentralized peer (CBBA, time-discounted reward; :mod:`creds.cbba`).
PEER = "cbba"
DEFAULT_METHODS = (*METHODS, EXCHANGE, PEER)
#: Methods of the range-limited study.
RANGE_METHODS = ("baseline", "creds", PEER)
#: Methods of the spread-rate sweep and of the robustness study.
SWEEP_METHODS = ("baseline", "creds", PEER)
#: The paper's numbers, transcribed from the seed's LaTeX.
PUBLISHED = Path(__file__).resolve().parents[1] / "data" / "paper_published.json"


def published() -> dict[str, Any]:
    """The paper's numbers, with their source (``analysis/data/paper_published.json``)."""
    return dict(json.loads(PUBLISHED.read_text(encoding="utf-8")))
