"""The numpy runtime of the speed models: shipped files, uncertainty, out-of-domain, loading."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from terrain_speed.artifacts import sha256_file
from terrain_speed.learning import model_files
from terrain_speed.learning import speed_models as sm
from terrain_speed.learning.domain import grid_bracket, grid_corners
from terrain_speed.learning.network import adjust_samples
from terrain_speed.learning.speed_models import (
    LearnedSpeedModels,
    ModelFileError,
    UncertaintySettings,
)

SHIPPED = sm.DEFAULT_MODELS_DIR


@pytest.fixture(scope="module")
def models() -> LearnedSpeedModels:
    return LearnedSpeedModels.load()


@pytest.fixture()
def model_dir(tmp_path: Path) -> Path:
    """A scratch copy of the shipped model set, to damage."""
    return Path(shutil.copytree(SHIPPED, tmp_path / "models"))


def test_runtime_never_imports_jax() -> None:
    code = (
        "import sys, math\n"
        "from terrain_speed.learning.speed_models import LearnedSpeedModels\n"
        "m = LearnedSpeedModels.load()\n"
        "m.flat_max_speed(0.5, math.radians(90), 1.0)\n"
        "m.uphill_min_speed(mu=1.0, angle_rad=0.5, length_m=1.0)\n"
        "assert 'jax' not in sys.modules, 'jax was imported'\n"
        "assert 'terrain_speed.learning.train' not in sys.modules\n"
        # The CLI names bad labels and model files without starting the trainer either.
        "import terrain_speed.cli, terrain_speed.learning.training_data\n"
        "assert 'jax' not in sys.modules, 'the CLI imported jax'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


def test_shipped_models_match_the_vehicle_and_seed_grids() -> None:
    """Fails when the code would now produce other sweeps than the shipped models learnt from."""
    from terrain_speed.data.grids import load_grid
    from terrain_speed.data.provenance import provenance_hash
    from terrain_speed.vehicle.jackal import VehicleParams

    vehicle = VehicleParams().hash()
    for name in model_files.NETWORK_NAMES:
        meta = json.loads((SHIPPED / f"{name}.json").read_text())
        assert meta["vehicle_hash"] == vehicle, f"{name}: trained for another vehicle; retrain"
        prov = meta["labels_provenance"]
        for file, kind in (
            ("flat_labels.parquet", "flat"),
            ("ramp_labels.parquet", "ramp"),
            ("lookahead.json", "stopping"),
        ):
            expected = provenance_hash(kind, load_grid(kind, preset="seed"))
            assert prov[file]["source_provenance_hash"] == expected, f"{name}: {file} is stale"
            assert prov[file]["vehicle_hash"] == vehicle
        assert meta["labels_sha256"]["lookahead.json"] == sha256_file(SHIPPED / "lookahead.json")


@pytest.mark.parametrize("name", model_files.NETWORK_NAMES)
def test_fast_query_equals_batched_formula(models: LearnedSpeedModels, name: str) -> None:
    """The preallocated single-query path computes what the plain batched network computes."""
    fresh = LearnedSpeedModels.load()  # its generators are at their start
    net = fresh.networks[name]
    raw = {
        "flat": (0.09, math.radians(60), 1.5),
        "traversability": (1.5, -0.5, 0.5),
        "downhill": (0.5, -0.5, 2.0),  # on the label grid: the corner guard asks nothing more
        "uphill": (1.0, 0.5, 1.0),
        "uphill_max": (1.0, 0.6, 1.0),
        "flat_feasible": (0.5, math.radians(90), 0.45),  # on its boundary: p far from 0 and 1
    }[name]
    rng = np.random.default_rng([fresh.settings.seed, model_files.NETWORK_NAMES.index(name)])
    samples = net.samples(np.array([raw]), fresh.settings.samples, rng)
    if name == "traversability":
        length, angle, mu = raw
        got = fresh.ramp_traversable(length_m=length, angle_rad=angle, mu=mu)
        assert got == pytest.approx(samples.mean(), abs=1e-12)
        return
    if name == "flat_feasible":
        assert 0.05 < samples.mean() < 0.95
        assert fresh.flat_feasible(*raw) == pytest.approx(samples.mean(), abs=1e-12)
        return
    side = 1.0 if name == "uphill" else -1.0
    adjusted, mean, std = adjust_samples(net, samples, fresh.settings.std_multiple, side)
    call = {
        "downhill": fresh.downhill_max_speed,
        "uphill": fresh.uphill_min_speed,
        "uphill_max": fresh.uphill_max_speed,
    }
    pred = (
        fresh.flat_max_speed(*raw)
        if name == "flat"
        else call[name](mu=raw[0], angle_rad=raw[1], length_m=raw[2])
    )
    assert pred.in_domain and pred.note == ""
    assert pred.value_mps == pytest.approx(adjusted[0], abs=1e-12)
    assert pred.mean_mps == pytest.approx(mean[0], abs=1e-12)
    assert pred.std_mps == pytest.approx(std[0], abs=1e-12)
    assert pred.std_mps > 0


@pytest.mark.parametrize(
    ("mu", "delta_m"),
    [
        (0.09, 1.5),  # in the trained box
        (0.004, 1.5),  # mu below trained: scaled, partly unvouched
        (3.0, 0.01),  # mu above and delta below trained: clamped, slowest speed
        (0.5, 20.0),  # delta above trained: clamped
    ],
)
def test_batched_flat_queries_equal_one_call_per_turn(mu: float, delta_m: float) -> None:
    """`flat_max_speed_many` and `flat_feasible_many` answer what one call per turn answers,
    from the same noise draws (turns beyond the trained 165 degrees and negative ones too)."""
    turns = np.concatenate([np.linspace(-math.pi, math.pi, 37), [math.radians(170)] * 3])
    one, many = LearnedSpeedModels.load(), LearnedSpeedModels.load()
    single = [one.flat_max_speed(mu, float(t), delta_m) for t in turns]
    batch = many.flat_max_speed_many(mu, turns, delta_m)
    for field in ("value_mps", "mean_mps", "std_mps"):
        expected = np.array([getattr(q, field) for q in single])
        np.testing.assert_allclose(getattr(batch, field), expected, rtol=0, atol=1e-12)
    assert batch.vouched.tolist() == [q.vouched for q in single]
    expected_p = [one.flat_feasible(mu, float(t), delta_m) for t in turns]
    np.testing.assert_allclose(
        many.flat_feasible_many(mu, turns, delta_m), expected_p, rtol=0, atol=1e-12
    )
    # Both streams are where one call per turn leaves them: the next answers agree too.
    assert many.flat_max_speed(mu, 0.3, delta_m) == one.flat_max_speed(mu, 0.3, delta_m)


def test_batched_flat_queries_refuse_what_single_queries_refuse(
    models: LearnedSpeedModels,
) -> None:
    with pytest.raises(ValueError, match="finite"):
        models.flat_max_speed_many(0.5, np.array([0.1, math.nan]), 1.0)
    with pytest.raises(ValueError):
        models.flat_max_speed_many(0.0, np.array([0.1]), 1.0)
    with pytest.raises(ValueError, match="finite"):
        models.flat_feasible_many(0.5, np.array([math.inf]), 1.0)
    with pytest.raises(ValueError):
        models.flat_feasible_many(0.5, np.array([0.1]), 0.0)


def test_flat_feasible_marks_the_turns_no_tested_speed_kept_within_delta(
    models: LearnedSpeedModels,
) -> None:
    """The seed trials: pure pursuit cuts a 90 degree corner by ~0.43 m at 0.2 m/s, so at
    delta 0.3 m no speed is safe there; with 1 m of room, or on a straight, every speed is."""
    for mu in (0.05, 0.5, 1.0):
        assert models.flat_feasible(mu, math.radians(90), 0.3) < 0.5
        assert models.flat_feasible(mu, math.radians(90), 1.0) > 0.5
        assert models.flat_feasible(mu, 0.0, 0.25) > 0.5
        # Down to the planner's 0.05 m floor: at 0.1 m a 30 degree bend is cut too far.
        assert models.flat_feasible(mu, math.radians(30), 0.1) < 0.5
        assert models.flat_feasible(mu, 0.0, 0.05) > 0.5
    meta = models.networks["flat_feasible"].metadata
    assert meta["metrics"]["false_positives"] == 0  # no infeasible label called feasible
    with pytest.raises(ValueError, match="flat_feasible"):
        models.flat_feasible(math.nan, 0.0, 1.0)
    with pytest.raises(ValueError, match="must be > 0"):
        models.flat_feasible(0.5, 0.0, 0.0)


def test_adjustment_is_on_the_safe_side_and_reproducible() -> None:
    a, b = LearnedSpeedModels.load(), LearnedSpeedModels.load()
    for mu in (1.0, 0.5, 0.09, 0.05, 0.009):
        for turn_deg in (0, 45, 90, 135, 165):
            p = a.flat_max_speed(mu, math.radians(turn_deg), 1.0)
            assert p == b.flat_max_speed(mu, math.radians(turn_deg), 1.0)
            assert 0.2 <= p.value_mps <= p.mean_mps + 1e-12 <= 2.0 + 1e-12
            if p.mean_mps < 2.0:  # a mean at the top speed was clipped there
                assert p.value_mps == pytest.approx(max(0.2, p.mean_mps - 2 * p.std_mps), abs=1e-9)
    up = a.uphill_min_speed(mu=0.5, angle_rad=0.5, length_m=2.0)
    assert up.value_mps >= up.mean_mps
    down = a.downhill_max_speed(mu=0.5, angle_rad=-0.5, length_m=2.0)
    assert down.value_mps <= down.mean_mps


def test_multiple_zero_returns_the_mean() -> None:
    m = LearnedSpeedModels.load(settings=UncertaintySettings(samples=4, std_multiple=0.0))
    p = m.flat_max_speed(0.09, 1.0, 2.0)
    assert p.value_mps == pytest.approx(p.mean_mps)
    assert m.networks["flat"].point(np.array([[0.09, 1.0, 2.0]]))[0] == pytest.approx(
        p.mean_mps, abs=0.1
    )


def test_out_of_domain_flat_is_conservative_and_reported() -> None:
    ref, ood = LearnedSpeedModels.load(), LearnedSpeedModels.load()
    mu_lo = ref.networks["flat"].domain["mu"][0]
    at_edge = ref.flat_max_speed(mu_lo, 0.5, 2.0)
    below = ood.flat_max_speed(mu_lo / 4, 0.5, 2.0)  # same noise draws as `at_edge`
    assert not below.in_domain and "mu" in below.note
    assert below.value_mps == pytest.approx(max(0.2, at_edge.value_mps * 0.5))
    sharp = ood.flat_max_speed(0.5, math.radians(175), 2.0)
    assert not sharp.in_domain and "turn" in sharp.note and sharp.value_mps == 0.2
    tight = ood.flat_max_speed(1.0, 0.0, 0.1)
    assert not tight.in_domain and "delta" in tight.note and tight.value_mps == 0.2
    ref2, ood2 = LearnedSpeedModels.load(), LearnedSpeedModels.load()
    grippy = ood2.flat_max_speed(1.5, 1.0, 9.0)  # easier side: clamped, not slowed
    assert not grippy.in_domain
    assert grippy.value_mps == ref2.flat_max_speed(1.0, 1.0, 4.0).value_mps
    assert ref.flat_max_speed(0.5, -1.0, 1.0).in_domain  # a turn's sign does not matter


def _networks_only() -> LearnedSpeedModels:
    """Returns the shipped networks without the arc table (fresh noise draws)."""
    shipped = LearnedSpeedModels.load()
    return LearnedSpeedModels(shipped.networks, shipped.lookahead)


def test_a_turn_extrapolated_below_the_slowest_trained_speed_is_not_vouched_for() -> None:
    """Below the trained mu the flat speed is the edge's x sqrt(mu / mu_min); where that
    falls under the slowest trained speed the network vouches for no speed (without the
    sharp-corner trials on ice of the arc table, no trial does)."""
    mu_lo = LearnedSpeedModels.load().networks["flat"].domain["mu"][0]
    seen = set()
    for turn_deg, delta_m in ((0.0, 2.0), (60.0, 1.0), (120.0, 0.3), (160.0, 0.3)):
        ref, ood = _networks_only(), _networks_only()  # same noise draws
        at_edge = ref.flat_max_speed(mu_lo, math.radians(turn_deg), delta_m)
        below = ood.flat_max_speed(mu_lo / 4, math.radians(turn_deg), delta_m)
        assert at_edge.vouched  # in the data: the trials speak for it
        assert below.vouched == (at_edge.value_mps * 0.5 >= 0.2)
        assert below.value_mps >= 0.2 and not below.in_domain
        assert below.vouched or "unvouched" in below.note
        seen.add(below.vouched)
    assert seen == {True, False}  # both sides of the rule were asked
    m = _networks_only()
    assert not m.flat_max_speed(mu_lo / 2, math.radians(175), 2.0).vouched  # and sharper
    assert m.flat_max_speed(0.5, math.radians(175), 2.0).vouched  # in-domain mu: floor stays


def _arcs_only() -> LearnedSpeedModels:
    """Returns the shipped networks and arc table without the crawl table."""
    shipped = LearnedSpeedModels.load()
    return LearnedSpeedModels(shipped.networks, shipped.lookahead, arcs=shipped.arcs)


def test_the_sharp_corner_trials_on_ice_vouch_for_the_turns_they_kept_within_delta() -> None:
    """Below the trained mu the arc sweep's radius-0 trials (mu 0.002 and 0.005) vouch for
    a turn where every grid corner around it kept the turn within delta at the slowest
    flat speed, 0.2 m/s: at mu 0.005 a 90 degree corner within 1 m, not a 150 degree one
    (the vehicle stalls in the pivot). The speed is the network's floor. Where they do not, the
    crawl trials vouch for the fastest crawl speed that they kept within delta with every
    slower one: the 150 degree corner at 0.15 m/s, not a 170 degree one (0.1 m/s stalls)."""
    cases = (
        (0.005, 90.0, 1.0, True, None),
        (0.005, 150.0, 1.0, False, 0.15),
        (0.005, 170.0, 1.0, False, None),
        (0.003, 90.0, 2.0, True, None),
        (0.003, 90.0, 1.0, False, 0.15),
        (0.001, 120.0, 1.0, False, None),
    )
    for mu, turn_deg, delta_m, arc_vouches, crawl_mps in cases:
        shipped, arcs, bare = LearnedSpeedModels.load(), _arcs_only(), _networks_only()
        assert shipped.crawls is not None and 0.002 in shipped.crawls.axes[1]
        got = shipped.flat_max_speed(mu, math.radians(turn_deg), delta_m)
        arc = arcs.flat_max_speed(mu, math.radians(turn_deg), delta_m)
        alone = bare.flat_max_speed(mu, math.radians(turn_deg), delta_m)
        assert not alone.vouched and arc.vouched is arc_vouches, (mu, turn_deg, arc.note)
        assert arc.value_mps == alone.value_mps == 0.2  # the network's floor, as it is
        assert got.vouched is (arc_vouches or crawl_mps is not None), (mu, turn_deg, got.note)
        want = arc.value_mps if crawl_mps is None else crawl_mps
        assert got.value_mps == pytest.approx(want), (mu, turn_deg, got.note)
        assert ("trials on that mu vouch" in got.note) is got.vouched
    batch = LearnedSpeedModels.load().flat_max_speed_many(
        0.005, np.radians([90.0, 150.0, 170.0]), 1.0
    )
    assert batch.vouched.tolist() == [True, True, False]
    assert batch.value_mps[1] == pytest.approx(0.15)


def test_out_of_domain_ramps_are_conservative_and_reported(models: LearnedSpeedModels) -> None:
    box = models.networks["traversability"].domain
    long_m = box["length_m"][1] * 2
    steep = box["angle_rad_abs"][1] + 0.2
    slippery = models.networks["uphill"].domain["mu"][0] / 3
    # 0.5 rad on mu 0.6: tan 0.55 > 0.8 * 0.6, friction alone cannot hold the vehicle there.
    for length, angle, mu in ((long_m, 0.5, 0.6), (1.0, steep, 1.0), (1.0, 0.5, slippery)):
        assert models.ramp_traversable(length_m=length, angle_rad=angle, mu=mu) == 0.0
        assert models.ramp_traversable(length_m=length, angle_rad=-angle, mu=mu) == 0.0
        down = models.downhill_max_speed(mu=mu, angle_rad=-angle, length_m=length)
        up = models.uphill_min_speed(mu=mu, angle_rad=angle, length_m=length)
        assert not down.in_domain and down.value_mps == models.networks["downhill"].output_lo
        assert not up.in_domain and up.value_mps == models.networks["uphill"].output_hi
        assert down.note and up.note
    short = models.uphill_min_speed(
        mu=1.0, angle_rad=0.5, length_m=0.1
    )  # easier side: clamped to the shortest trained
    assert not short.in_domain and "clamped" in short.note
    assert 0.0 <= models.ramp_traversable(length_m=1.0, angle_rad=0.5, mu=1.0) <= 1.0


def test_a_long_ramp_that_friction_holds_is_judged_at_the_longest_trained() -> None:
    ref, ood = LearnedSpeedModels.load(), LearnedSpeedModels.load()  # same noise draws
    l_hi = ref.networks["traversability"].domain["length_m"][1]
    for angle, mu in ((0.5, 1.0), (-0.45, 0.9)):  # tan 0.55 <= 0.8; tan 0.48 <= 0.72
        assert ood.ramp_traversable(
            length_m=2 * l_hi, angle_rad=angle, mu=mu
        ) == ref.ramp_traversable(length_m=l_hi, angle_rad=angle, mu=mu)
    up = ood.uphill_min_speed(mu=1.0, angle_rad=0.5, length_m=2 * l_hi)
    assert not up.in_domain and "friction holds" in up.note
    assert up.value_mps == ref.uphill_min_speed(mu=1.0, angle_rad=0.5, length_m=l_hi).value_mps
    # A gentle climb longer than trained is clamped to the longest trained, not refused.
    assert ood.ramp_traversable(length_m=2 * l_hi, angle_rad=0.11, mu=0.64) == ref.ramp_traversable(
        length_m=l_hi, angle_rad=0.11, mu=0.64
    )
    assert ref.ramp_traversable(length_m=l_hi, angle_rad=0.11, mu=0.64) > 0.5


def test_bad_inputs_raise(models: LearnedSpeedModels) -> None:
    with pytest.raises(ValueError, match="finite"):
        models.flat_max_speed(math.nan, 0.0, 1.0)
    with pytest.raises(ValueError):
        models.flat_max_speed(0.0, 0.0, 1.0)
    with pytest.raises(ValueError):
        models.uphill_min_speed(mu=0.5, angle_rad=math.inf, length_m=1.0)
    with pytest.raises(ValueError):
        UncertaintySettings(samples=1)


def test_lookahead_follows_the_shipped_table(models: LearnedSpeedModels) -> None:
    table = json.loads((SHIPPED / "lookahead.json").read_text())
    for b in table["bins"]:
        lo = b["mu_min"]
        probe = lo * 1.01 if lo > 0 else 1e-4
        assert models.lookahead_m(probe) == b["lookahead_m"]
    assert models.lookahead_m(1.5) == models.lookahead_m(1.0)
    slippery = [
        b["lookahead_m"]
        for b in table["bins"]
        if b["mu_min"] == min(x["mu_min"] for x in table["bins"])
    ]
    assert models.lookahead_m(1e-6) == slippery[0]


def _resign(model_dir: Path, name: str, **changes: object) -> None:
    """Rewrites a model's metadata with a valid checksum (a consistent but mismatched file)."""
    path = model_dir / f"{name}.json"
    meta = {**json.loads(path.read_text()), **changes}
    meta["metadata_sha256"] = model_files._metadata_digest(meta)
    path.write_text(json.dumps(meta))


def test_load_round_trip_of_a_copy(model_dir: Path) -> None:
    assert LearnedSpeedModels.load(model_dir).flat_max_speed(0.5, 1.0, 1.0).in_domain


@pytest.mark.parametrize(
    "damage, message",
    [
        (lambda d: (d / "uphill.npz").unlink(), "uphill.npz: (file): no such file"),
        (lambda d: (d / "flat.json").unlink(), "flat.json: (file): no such file"),
        (lambda d: (d / "lookahead.json").unlink(), "lookahead.json: (file): no such file"),
        (lambda d: _flip_byte(d / "downhill.npz"), "downhill.npz: (file): checksum mismatch"),
        (lambda d: _truncate(d / "flat.json"), "flat.json: (file): not valid JSON"),
        (
            lambda d: _edit_json(d / "uphill.json", hidden=11),
            "uphill.json: metadata_sha256: checksum mismatch",
        ),
        (lambda d: _edit_text(d / "lookahead.json"), "lookahead.json: (file): sha256 differs"),
        (lambda d: _resign(d, "flat", format_version=99), "flat.json: format_version: 99"),
        (
            lambda d: _resign(d, "flat", format_version=1),
            "format_version: 1 (a four-network set without uphill_max",
        ),
        (lambda d: (d / "uphill_max.json").unlink(), "uphill_max.json: (file): no such file"),
        (
            lambda d: _resign(d, "flat", format_version=2),
            "format_version: 2 (a five-network set without flat_feasible)",
        ),
        (
            lambda d: (d / "flat_feasible.npz").unlink(),
            "flat_feasible.npz: (file): no such file",
        ),
        (
            lambda d: _resign(d, "downhill", inputs=["mu", "length_m", "angle_rad"]),
            "downhill.json: inputs",
        ),
        (
            lambda d: _resign(d, "uphill", labels_sha256={"lookahead.json": "0" * 64}),
            "uphill.json: labels_sha256: trained on other labels",
        ),
    ],
)
def test_load_fails_clearly(model_dir: Path, damage, message: str) -> None:  # type: ignore[no-untyped-def]
    damage(model_dir)
    with pytest.raises(ModelFileError) as err:
        LearnedSpeedModels.load(model_dir)
    assert message in str(err.value)
    assert str(model_dir) in str(err.value)


def test_load_missing_directory(tmp_path: Path) -> None:
    with pytest.raises(ModelFileError, match="no such directory"):
        LearnedSpeedModels.load(tmp_path / "nope")


def _flip_byte(path: Path) -> None:
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))


def _truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])


def _edit_json(path: Path, **arch: object) -> None:
    meta = json.loads(path.read_text())
    meta["architecture"].update(arch)
    path.write_text(json.dumps(meta))


def _edit_text(path: Path) -> None:
    path.write_text(path.read_text().replace('"lookahead_m": ', '"lookahead_m":  ', 1))


def test_uphill_max_bounds_steep_climbs_below_their_measured_flip(
    models: LearnedSpeedModels,
) -> None:
    # The seed labels: 1 m at +0.6 rad on mu = 1 is safe at 0.1-1.6 m/s and flips from 1.7;
    # the adjusted bound must not exceed the measured max, and must leave a band above the
    # uphill minimum (the ramp stays traversable).
    up_max = models.uphill_max_speed(mu=1.0, angle_rad=0.6, length_m=1.0)
    up_min = models.uphill_min_speed(mu=1.0, angle_rad=0.6, length_m=1.0)
    assert up_max.in_domain and up_max.value_mps <= 1.6
    assert up_min.value_mps < up_max.value_mps
    # Harder than trained (steeper than the trained 0.9 rad): not trusted, the slowest speed.
    steep = models.uphill_max_speed(mu=1.0, angle_rad=1.0, length_m=1.0)
    assert not steep.in_domain and steep.value_mps == models.networks["uphill_max"].output_lo


def test_braking_deceleration_follows_the_measured_stopping_distances(
    models: LearnedSpeedModels,
) -> None:
    table = models.lookahead
    v = table.stop_speed_mps
    for mu, d in table.stopping:  # at a measured mu: exactly v^2 / (2 d)
        assert models.braking_decel_mps2(mu) == pytest.approx(v * v / (2 * d), rel=1e-9)
    mus = [m for m, _ in table.stopping]
    a = [models.braking_decel_mps2(m) for m in np.geomspace(mus[0] / 2, 1.0, 25)]
    assert all(x < y for x, y in zip(a, a[1:], strict=False))  # more grip, harder braking
    with pytest.raises(ValueError):
        models.braking_decel_mps2(0.0)


def test_grid_bracket():
    grid = (0.05, 0.09, 0.2, 0.5, 1.0)
    assert grid_bracket(grid, 0.09) == (0.09,)
    assert grid_bracket(grid, 0.1625) == (0.09, 0.2)
    assert grid_bracket(grid, 0.01) == (0.05,) and grid_bracket(grid, 2.0) == (1.0,)
    assert grid_bracket((), 0.3) == (0.3,)


def test_corner_guard_keeps_descents_no_better_than_the_grid_around(
    models: LearnedSpeedModels,
) -> None:
    """Between grid points a descent is judged no more traversable, and no faster, than at
    the easier label-grid corner of its cell (shorter, shallower; its robust label holds on
    the harder ones) at both neighbouring mu (the shipped set records its grid)."""
    trav, down = models.networks["traversability"], models.networks["downhill"]
    assert trav.grid and down.grid

    # Each call draws fresh noise (one draw's adjusted speed scatters by ~0.2 m/s), so the
    # guard's bound holds for the means over many draws; reseeded, the draws are fixed.
    models.reseed()

    def mean_of(f, *args: float) -> float:
        return float(np.mean([f(*args) for _ in range(200)]))

    def downhill(mu: float, angle: float, length: float) -> float:
        return models.downhill_max_speed(mu=mu, angle_rad=angle, length_m=length).value_mps

    def traversable(length: float, angle: float, mu: float) -> float:
        return models.ramp_traversable(length_m=length, angle_rad=angle, mu=mu)

    for length, angle, mu in ((0.7, -0.75, 0.13), (2.4, -0.45, 0.3), (1.2, -0.25, 0.07)):
        easier = [
            (min(grid_bracket_of(trav, "length_m", length)), a, m)
            for a in (max(grid_bracket_of(trav, "angle_rad", angle)),)  # signed: shallower
            for m in grid_bracket_of(trav, "mu", mu)
        ]
        assert len(easier) == 2
        p = mean_of(traversable, length, angle, mu)
        assert p <= min(mean_of(traversable, *c) for c in easier) + 0.02
        v = mean_of(downhill, mu, angle, length)
        assert v <= min(mean_of(downhill, m, a, ln) for ln, a, m in easier) + 0.05


def test_corner_guard_asks_the_easier_corner_along_length_and_angle(
    models: LearnedSpeedModels,
) -> None:
    """Along mu both neighbours; along length and angle only the shorter, shallower one."""
    trav, down = models.networks["traversability"], models.networks["downhill"]
    got = set(grid_corners(trav, (1.2, -0.45, 0.3)))
    assert got == {(1.0, -0.4, 0.2), (1.0, -0.4, 0.5)}
    got = set(grid_corners(down, (0.3, 0.45, 1.2)))
    assert got == {(0.2, 0.4, 1.0), (0.5, 0.4, 1.0)}
    assert grid_corners(down, (0.2, 0.8, 1.0)) == []  # on the grid: nothing


def grid_bracket_of(net, key: str, x: float) -> tuple[float, ...]:  # type: ignore[no-untyped-def]
    return grid_bracket(net.grid[key], x)
