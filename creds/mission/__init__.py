"""Closed-loop missions: :func:`simulate` a UAV team that searches, detects, replans, flies and quenches.

Where the code lives:

* :mod:`~creds.mission.simulation`: the model (its docstring), the event loop
  (routes, quench, replanning) and :func:`simulate`;
* :mod:`~creds.mission.results`: what a mission returns
  (:class:`MissionResult`, :class:`Replan`, :class:`Trace`) and the mode and
  fire-status codes;
* :mod:`~creds.mission.search_loop`: the UAVs' motion and search;
* :mod:`~creds.mission.sensing`: detections;
* :mod:`~creds.mission.sharing`: who learns a detection (:data:`SHARING`);
* :mod:`~creds.mission.oms`: the OMS search (Lévy, Brownian and DDB levels);
* :mod:`~creds.mission.loss_anatomy`: why a mission lost a fire.
"""

from __future__ import annotations

from .results import IDLE, MODE_NAMES, QUENCH, SEARCH, TRAVEL, MissionResult, Replan, Trace
from .sharing import SHARING
from .simulation import OBSERVABILITY, PLANNERS, default_planner, simulate

__all__ = ["IDLE", "MODE_NAMES", "OBSERVABILITY", "PLANNERS", "QUENCH", "SEARCH", "SHARING",
           "TRAVEL", "MissionResult", "Replan", "Trace", "default_planner", "simulate"]
