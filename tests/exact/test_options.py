"""Each exact backend's options dataclass holds the options analysis/options.py declares, with their defaults."""

from __future__ import annotations

import dataclasses

import pytest

from analysis import options as declared
from exact import cpsat, milp
from exact.options import OPTIONS, NetworkOptions


@pytest.mark.parametrize("method", sorted(OPTIONS))
def test_dataclass_fields_are_the_declared_options(method):
    decl = {o.name: o.default for o in declared.declared(method) or ()}
    fields = {f.name: f.default for f in dataclasses.fields(OPTIONS[method])}
    assert set(fields) == set(decl), method
    for name, default in fields.items():
        want = decl[name]
        if isinstance(default, tuple):  # a pair is declared as a JSON list
            want = tuple(want)
        assert default == want, (method, name, default, want)


def test_one_network_default_for_milp_and_cpsat():
    assert milp.NETWORK_MAX_ARCS == cpsat.NETWORK_MAX_ARCS == NetworkOptions.network_max_arcs


def test_options_are_converted_and_checked():
    o = OPTIONS["cpsat"].from_mapping({"workers": 1, "network_margins": [0.1, 0.05]})
    assert o.workers == 1 and o.network_margins == (0.1, 0.05) and o.tolerance == 1e-3
    with pytest.raises(dataclasses.FrozenInstanceError):
        o.workers = 2  # type: ignore[misc]
    with pytest.raises(ValueError, match="does not take option"):
        OPTIONS["milp"].from_mapping({"resolution": 0.1})
    with pytest.raises(ValueError, match="resolution must be positive"):
        OPTIONS["cpsat"].from_mapping({"resolution": 0.0})
    assert OPTIONS["routes"].from_mapping({"force_cg": True}).mode == "cg"
