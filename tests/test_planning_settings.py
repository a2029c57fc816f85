"""The planner's settings (`planning.settings`): validation of every group, and
`params_with` on dotted, legacy and fixed names."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import pytest

from terrain_speed.planning import PlannerParams, params_with
from terrain_speed.planning.settings import (
    LEGACY_NAMES,
    AlignmentSettings,
    BrakingSettings,
    ReactionSettings,
    TractionSettings,
)


def test_params_with_applies_overrides_by_type_and_names_bad_ones():
    p = params_with(["alignment_ticks=0", "pursuit.gain=1.5", "envelope.stop_at_goal=false"])
    assert (p.alignment.ticks, p.pursuit.gain, p.envelope.stop_at_goal) == (0, 1.5, False)
    assert params_with([]) == PlannerParams()
    assert params_with(["reaction_rule=table"]).reaction.rule == "table"
    assert params_with(["reaction.rule=table"]) == params_with(["reaction_rule=table"])
    with pytest.raises(ValueError) as info:
        params_with(["warp=1", "alignment_eps_rad=nan", "pursuit.nope=2", "gain"])
    text = str(info.value)
    for part in ("'warp'", "alignment_eps_rad", "pursuit.nope", "NAME=VALUE"):
        assert part in text
    with pytest.raises(ValueError, match="reaction_rule"):
        params_with(["reaction_rule=guess"])


def test_route_cost_and_corner_rule_are_validated():
    with pytest.raises(ValueError, match="route_cost"):
        params_with(["route_cost=length"])
    with pytest.raises(ValueError, match="corner_rule"):
        params_with(["corner_rule=square"])


# --- validation of every group -------------------------------------------------------------
def _groups() -> list[Any]:
    """Returns the default of every settings group of the planner (pursuit's included)."""
    defaults = PlannerParams()
    out = []
    for f in dataclasses.fields(defaults):
        group = getattr(defaults, f.name)
        if dataclasses.is_dataclass(group) and any(g.metadata for g in dataclasses.fields(group)):
            out.append(group)
    return out


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _out_of_range() -> list[Any]:
    """Returns (group class, field, a value outside its range) for every bound of every
    setting: just below an open lower bound, one below a closed one, one above the upper."""
    cases = []
    for group in _groups():
        cls = type(group)
        for f in dataclasses.fields(group):
            meta, default = f.metadata, getattr(group, f.name)
            if meta.get("choices") is not None:
                cases.append(pytest.param(cls, f.name, "nonsense", id=f"{cls.__name__}.{f.name}"))
                continue
            if not _is_number(default):
                continue
            kind = type(default)
            if meta.get("lo") is not None:
                low = meta["lo"] if meta.get("lo_open") else meta["lo"] - kind(1)
                cases.append(pytest.param(cls, f.name, low, id=f"{cls.__name__}.{f.name}-low"))
            if meta.get("hi") is not None:
                high = meta["hi"] + kind(1)
                cases.append(pytest.param(cls, f.name, high, id=f"{cls.__name__}.{f.name}-high"))
            if kind is float:
                cases.append(pytest.param(cls, f.name, math.nan, id=f"{cls.__name__}.{f.name}-nan"))
    return cases


def test_every_group_declares_the_range_of_every_number():
    defaults = PlannerParams()
    groups = [getattr(defaults, f.name) for f in dataclasses.fields(defaults)]
    groups = [g for g in groups if dataclasses.is_dataclass(g)]
    assert [type(g).__name__ for g in _groups()] == [type(g).__name__ for g in groups]
    assert len(_groups()) == 16  # pure pursuit's own settings included
    unranged = [
        f"{type(g).__name__}.{f.name}"
        for g in _groups()
        for f in dataclasses.fields(g)
        if _is_number(getattr(g, f.name))
        and f.metadata.get("lo") is None
        and f.metadata.get("hi") is None
    ]
    assert unranged == []


@pytest.mark.parametrize(("cls", "name", "value"), _out_of_range())
def test_every_group_rejects_a_value_outside_its_range_naming_group_and_field(cls, name, value):
    with pytest.raises(ValueError) as info:
        cls(**{name: value})
    message = str(info.value)
    assert message.startswith(f"{cls.__name__}.{name}: ")
    assert ("is not one of" if isinstance(value, str) else "is outside") in message


def test_validation_messages_give_the_value_and_the_range_of_every_bad_field():
    with pytest.raises(ValueError) as info:
        BrakingSettings(safety_factor=0.0)
    assert str(info.value) == "BrakingSettings.safety_factor: 0.0 is outside (0.0, 1.0]"
    with pytest.raises(ValueError) as info:
        AlignmentSettings(eps_rad=4.0, ticks=-1)
    assert str(info.value) == (
        f"AlignmentSettings.eps_rad: 4.0 is outside [0.0, {math.pi}]; "
        "AlignmentSettings.ticks: -1 is outside [0, inf]"
    )
    with pytest.raises(ValueError) as info:
        ReactionSettings(rule="guess")
    assert str(info.value) == ("ReactionSettings.rule: 'guess' is not one of ('envelope', 'table')")
    with pytest.raises(ValueError, match=r"^top_speed_mps: 0.0 is outside \(0.0, inf\]$"):
        PlannerParams(top_speed_mps=0.0)


def test_values_on_a_closed_bound_are_accepted():
    assert BrakingSettings(safety_factor=1.0).safety_factor == 1.0
    assert AlignmentSettings(ticks=0, eps_rad=0.0).ticks == 0
    assert AlignmentSettings(eps_rad=math.pi).eps_rad == math.pi
    assert TractionSettings(accel_share=math.inf, misaligned_share=0.0).accel_share == math.inf


# --- params_with ---------------------------------------------------------------------------
def _at(params: PlannerParams, dotted: str) -> Any:
    value: Any = params
    for part in dotted.split("."):
        value = getattr(value, part)
    return value


def _other_value(dotted: str) -> str:
    """Returns, as text, a valid value of the setting `dotted` that is not its default."""
    group_name, name = dotted.split(".")
    group = getattr(PlannerParams(), group_name)
    field = next(f for f in dataclasses.fields(group) if f.name == name)
    default, meta = getattr(group, name), field.metadata
    if isinstance(default, bool):
        return str(not default).lower()
    if isinstance(default, str):
        return next(c for c in meta["choices"] if c != default)
    if isinstance(default, int):
        return str(default + 1)
    hi = meta.get("hi")
    return repr((default + hi) / 2 if hi is not None and default < hi else default + 0.25)


@pytest.mark.parametrize(("legacy", "dotted"), sorted(LEGACY_NAMES.items()))
def test_a_legacy_name_sets_the_same_setting_as_its_dotted_name(legacy: str, dotted: str):
    text = _other_value(dotted)
    by_legacy = params_with([f"{legacy}={text}"])
    assert by_legacy == params_with([f"{dotted}={text}"]) != PlannerParams()
    default = _at(PlannerParams(), dotted)
    expected = (text == "true") if isinstance(default, bool) else type(default)(text)
    assert _at(by_legacy, dotted) == expected


def test_params_with_reads_values_as_their_settings_type_and_names_bad_ones():
    p = params_with(["alignment.ticks=3", "braking.margin_m=0.7", "routing.cost=time"])
    assert (p.alignment.ticks, p.braking.margin_m, p.routing.cost) == (3, 0.7, "time")
    assert type(p.alignment.ticks) is int and type(p.braking.margin_m) is float
    assert params_with(["alignment.ticks=3", "alignment_ticks=4"]).alignment.ticks == 4
    kept = params_with(["alignment.ticks=5"], base=p)
    assert (kept.alignment.ticks, kept.braking.margin_m, kept.routing.cost) == (5, 0.7, "time")
    bad = {
        "alignment.ticks=-1": "AlignmentSettings.ticks: -1 is outside [0, inf]",
        "alignment.ticks=1.5": "'alignment.ticks=1.5': invalid literal for int()",
        "envelope.stop_at_goal=yes": "'yes' is not true or false",
        "braking.margin_m=nan": "'nan' is not a number",
        "alignment=3": "'alignment' is not a planner setting",
        "alignment.ticks=": "expected NAME=VALUE",
    }
    for spec, part in bad.items():
        with pytest.raises(ValueError) as info:
            params_with([spec])
        assert part in str(info.value), spec


def test_fixed_names_are_accepted_only_at_their_value():
    assert params_with(["control_dt_s=0.02", "control_dt_s=0.020"]) == PlannerParams()
    assert params_with(["alignment_reference=pursuit"]) == PlannerParams()
    refused = {
        "control_dt_s=0.01": "control_dt_s is 0.02 (the loop's tick, not a planner setting)",
        "control_dt_s=fast": "control_dt_s is 0.02",
        "alignment_reference=path": "alignment_reference is 'pursuit' (eq. 4's reference",
    }
    for spec, part in refused.items():
        with pytest.raises(ValueError) as info:
            params_with([spec])
        assert f"{spec!r}: {part}" in str(info.value)


def test_a_count_of_ticks_must_be_a_whole_number():
    with pytest.raises(ValueError, match="AlignmentSettings.ticks: 2.5 is not a whole number"):
        AlignmentSettings(ticks=2.5)  # type: ignore[arg-type]
    assert AlignmentSettings(ticks=3).ticks == 3


def test_pure_pursuit_settings_are_validated():
    with pytest.raises(ValueError, match="PursuitParams.spacing_m"):
        params_with(["pursuit.spacing_m=0"])
    with pytest.raises(ValueError, match="PursuitParams.gain"):
        params_with(["pursuit.gain=-1"])
