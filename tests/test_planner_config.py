"""The ``[planner]`` config section: values of the paper, and errors that name the field."""

from __future__ import annotations

import pytest
import tomllib

from r1opt.config import DEFAULT_CONFIG, ConfigError, parse_config


def _with_planner(**changes) -> dict:
    data = tomllib.loads(DEFAULT_CONFIG.read_text())
    for dotted, value in changes.items():
        table = data["planner"]
        *parents, leaf = dotted.split("__")
        for name in parents:
            table = table[name]
        table[leaf] = value
    return data


def test_paper_hysteresis_thresholds(cfg):
    assert cfg.planner.decoder.s_on == 0.06 and cfg.planner.decoder.s_off == 0.02  # paper §9.3
    assert cfg.planner.kind in ("reactive", "mpc")


@pytest.mark.parametrize("changes, field", [
    ({"decoder__s_off": 0.1}, "planner.decoder"),
    ({"mpc__solver": "qpoases"}, "planner.mpc.solver"),
    ({"mpc__solver": "ipopt"}, "planner.mpc.solver"),
    ({"mpc__replan_every": 16}, "planner.mpc"),
    ({"twist_max": [1.0, 1.0]}, "planner.twist_max"),
    ({"kp": [1.0, -1.0, 1.0]}, "planner.kp"),
    ({"kind": "pid"}, "planner.kind"),
    ({"toppra__max_slowdown": 0.5}, "planner.toppra.max_slowdown"),
])
def test_bad_planner_values_name_the_field(changes, field):
    with pytest.raises(ConfigError, match=f"r1pro.toml.*{field}"):
        parse_config(_with_planner(**changes), DEFAULT_CONFIG)
