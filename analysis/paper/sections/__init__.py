"""The sections of the paper page, in page order (:data:`SECTIONS`); a new section is one module and one entry."""

from __future__ import annotations

from ..section import Section
from . import (
    ablation,
    belief,
    boxes,
    calibration,
    ceiling,
    claims,
    convergence,
    header,
    indices,
    losses,
    messages,
    paired,
    po_sharing,
    scalability,
    scenario,
    success,
    sweep,
)

#: Every section, in the order of the page; :func:`analysis.paper.grid` runs their tasks and
#: :func:`analysis.paper.write_outputs` writes them in this order.
SECTIONS: tuple[Section, ...] = (
    header.SECTION, claims.SECTION, success.SECTION, losses.SECTION, po_sharing.SECTION,
    scenario.SECTION, calibration.SECTION, sweep.SECTION, paired.SECTION, ablation.SECTION,
    ceiling.SECTION, indices.SECTION, convergence.SECTION, scalability.SECTION, belief.SECTION,
    messages.SECTION, boxes.SECTION)
