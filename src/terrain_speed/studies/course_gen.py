"""Random course files for safety campaigns: turns, straights, ramps, friction zones, walls.

Courses are drawn from the whole space the course format allows, bounded by what the vehicle
can physically attempt: turns up to 172 degrees (past the 165 degrees the paper trained on),
ramps from 0.1 to 0.9 rad and 0.5 to 4.5 m (past the paper's 0.4-0.6 rad and 0.5-3 m grid,
section V-C-1), so some climbs are too steep or too slippery to cross at any speed and some
descents flip the vehicle at any speed, and friction from 0.009 to 1.0 (a few down to 0.004)
on the floor and in zones. A course is valid when `course.load_course` accepts it and its
geometry is consistent:

- ramps keep `deviation_m + 0.5` m from every turn: the scene joins raised ground at a vertex
  with a disc of radius `deviation_m`, which would otherwise cover the end of the ramp;
- no ground element (ramp, raised or floor stretch, `deviation_m` either side of a path)
  overlaps another at a different height, so alternatives never cut through each other's ramps;
- every path ends at the start height when there are alternatives (they share the goal);
- friction is uniform over each ramp and raised stretch, because the scene gives such a geom
  the friction at its centre (`scene._add_raised_ground`), and the sensed map must match the
  physics.

Each course `i` of a seed is drawn from its own generator `default_rng([seed, i])`, so course 7
is the same file whatever `n` is. The ranges are `course_profiles`; the parts are drawn by
`course_draw` and `course_ramps` and checked by `course_elements`; this module puts a course
together and writes the files.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from shapely.geometry import LineString, Polygon

from terrain_speed.artifacts import write_atomic
from terrain_speed.studies.course_draw import (
    alternative_path,
    check_polyline,
    draw_mu,
    log_uniform,
    main_path,
    zone_polygon,
)
from terrain_speed.studies.course_elements import (
    Element,
    Reject,
    check_heights,
    keeps_friction_uniform,
    path_elements,
)
from terrain_speed.studies.course_profiles import PROFILES, CourseGenParams
from terrain_speed.studies.course_ramps import rounded, with_ramps
from terrain_speed.studies.map_errors import with_map_error
from terrain_speed.world.course_schema import CourseError, parse_course

__all__ = [
    "MANIFEST_NAME",
    "PROFILES",
    "CourseGenParams",
    "course_yaml",
    "generate_courses",
    "random_course_data",
    "verify_manifest",
]

MANIFEST_NAME = "manifest.json"
MAP_STREAM = 19  # the map errors draw from their own stream: the ground stays as drawn


@dataclasses.dataclass
class _Paths:
    """The paths of a course being drawn: waypoints, course-file entries and their ground."""

    polylines: list[np.ndarray]
    entries: list[dict[str, Any]]  # {"name", "waypoints", "ramps"} as in the file
    elements: list[Element]

    def ground(self, delta_m: float, start_z_m: float) -> list[Element]:
        """Returns the ground elements of every path with its current ramps."""
        return [
            e
            for k, (pts, entry) in enumerate(zip(self.polylines, self.entries, strict=True))
            for e in path_elements(k, pts, entry["ramps"], delta_m, start_z_m)
        ]


def _draw_paths(
    rng: np.random.Generator,
    delta_m: float,
    start_z_m: float,
    n_alternatives: int,
    must_return: bool,
    p: CourseGenParams,
) -> _Paths:
    """Returns the main path and up to `n_alternatives` detours, each with its ramps."""
    main = main_path(rng, p)
    check_polyline(main, p, min_segment_m=p.segment_length_m[0])
    ramps, elements = with_ramps(rng, 0, main, [], delta_m, start_z_m, must_return, p)
    drawn = _Paths([main], [{"name": "main", "waypoints": main.tolist(), "ramps": ramps}], elements)
    for _ in range(n_alternatives):
        k = len(drawn.entries)
        for _attempt in range(20):
            try:
                alt = alternative_path(rng, main, delta_m, p)
                check_polyline(alt, p, min_segment_m=2.0)
                ramps, own = with_ramps(
                    rng, k, alt, drawn.elements, delta_m, start_z_m, must_return, p
                )
            except Reject:
                continue
            drawn.polylines.append(alt)
            drawn.entries.append({"name": f"detour_{k}", "waypoints": alt.tolist(), "ramps": ramps})
            drawn.elements += own
            break
    return drawn


def _round_corners(
    rng: np.random.Generator, drawn: _Paths, delta_m: float, start_z_m: float, p: CourseGenParams
) -> None:
    """Rounds every path's corners by arcs (moving its ramps along) and checks the ground."""
    for k, entry in enumerate(drawn.entries):
        drawn.polylines[k], entry["ramps"] = rounded(
            rng, drawn.polylines[k], entry["ramps"], delta_m, p
        )
        entry["waypoints"] = drawn.polylines[k].tolist()
    drawn.elements = drawn.ground(delta_m, start_z_m)
    check_heights(drawn.elements)


def _ramp_surfaces(
    rng: np.random.Generator, elements: list[Element], p: CourseGenParams
) -> list[dict[str, Any]]:
    """Returns zones that give some ramps their own surface (built ramps are often of
    another material than the ground around them)."""
    zones = []
    for e in elements:
        if e.sloped and rng.random() < p.ramp_surface_share:
            # The ramp's rectangle, widened sideways only: its ends meet the ground before and
            # after it edge to edge, so the zone covers the ramp and nothing else raised.
            c0, _, _, c3 = np.asarray(e.shape.exterior.coords)[:4]
            c1, c2 = np.asarray(e.shape.exterior.coords)[1:3]
            side = 0.5 * (c3 - c0)
            grow = side * (0.3 / float(np.linalg.norm(side)))
            vertices = np.round(np.asarray([c0 - grow, c1 - grow, c2 + grow, c3 + grow]), 3)
            if keeps_friction_uniform(Polygon(vertices), elements):
                mu = round(log_uniform(rng, *p.ramp_surface_mu), 4)
                zones.append({"friction": mu, "polygon": vertices.tolist()})
    return zones


def _friction_zones(
    rng: np.random.Generator, drawn: _Paths, delta_m: float, p: CourseGenParams
) -> list[dict[str, Any]]:
    """Returns patches of other friction near the paths (4 tries each to place one)."""
    zones = []
    for _ in range(int(rng.integers(p.zones[0], p.zones[1] + 1))):
        for _attempt in range(4):
            pts = drawn.polylines[int(rng.integers(len(drawn.polylines)))]
            line = LineString(pts)
            c = np.asarray(line.interpolate(rng.uniform(0.0, line.length)).coords[0])
            shape = zone_polygon(rng, c + rng.uniform(-delta_m, delta_m, size=2), p)
            vertices = np.round(np.asarray(shape.exterior.coords)[:-1], 3)
            poly = Polygon(vertices)
            if poly.is_valid and poly.area >= 0.5 and keeps_friction_uniform(poly, drawn.elements):
                zones.append({"friction": draw_mu(rng, p), "polygon": vertices.tolist()})
                break
    return zones


def _draw(rng: np.random.Generator, name: str, p: CourseGenParams) -> dict[str, Any]:
    """Returns one course drawn from `rng`, or raises Reject or CourseError to draw again."""
    walls = bool(rng.random() < p.walls_share)
    delta = round(rng.uniform(*(p.deviation_walls_m if walls else p.deviation_open_m)), 2)
    start_z = round(rng.uniform(0.3, 1.5), 2) if rng.random() < p.raised_start_share else 0.0
    n_alternatives = int(rng.integers(p.alternatives[0], p.alternatives[1] + 1))
    must_return = n_alternatives > 0 or rng.random() < 0.7
    drawn = _draw_paths(rng, delta, start_z, n_alternatives, must_return, p)
    if start_z > 0.0 and all(not entry["ramps"] for entry in drawn.entries):
        start_z = 0.0  # nothing descends: a raised start would only be a raised floor
        drawn.elements = drawn.ground(delta, start_z)
    if p.corner_radius_m[1] > 0.0:
        _round_corners(rng, drawn, delta, start_z, p)
    data: dict[str, Any] = {
        "name": name,
        "friction": draw_mu(rng, p),
        "deviation_m": delta,
        "walls": walls,
        "start_elevation_m": start_z,
        "paths": drawn.entries,
        "zones": [],
    }
    data["zones"] += _ramp_surfaces(rng, drawn.elements, p)
    data["zones"] += _friction_zones(rng, drawn, delta, p)
    parse_course(data, source=name)  # the format's own validation, as a last word
    return data


def random_course_data(seed: int, index: int, params: CourseGenParams | None = None) -> dict:
    """Returns course `index` of `seed` as course-file data (a dict for YAML)."""
    p = params or CourseGenParams()
    rng = np.random.default_rng([seed, index])
    name = f"random_s{seed}_{index:04d}"
    for _ in range(p.max_tries):
        try:
            return _draw(rng, name, p)
        except (Reject, CourseError):
            continue
    raise RuntimeError(f"no valid course after {p.max_tries} draws (seed {seed}, index {index})")


def course_yaml(data: dict[str, Any], seed: int, index: int) -> str:
    """Returns the course as YAML text with a provenance comment."""
    header = (
        f"# random course {index} of seed {seed}, terrain_speed.studies.course_gen "
        f"(terrain-speed courses random)\n"
    )
    return header + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)


def generate_courses(
    n: int,
    seed: int,
    out_dir: str | Path,
    params: CourseGenParams | None = None,
    map_error: str | None = None,
) -> list[Path]:
    """Writes `n` random course files and a manifest (sha256 of each) into `out_dir`; with
    `map_error` (`map_errors.MAP_ERRORS`) each file's map differs from its ground that way
    (the ground is the same as without it)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    p = params or CourseGenParams()
    files = []
    digests = {}
    for i in range(n):
        data = random_course_data(seed, i, p)
        if map_error is not None:
            data = with_map_error(data, map_error, np.random.default_rng([seed, i, MAP_STREAM]))
        text = course_yaml(data, seed, i)
        path = out / f"course_{i:04d}.yaml"
        write_atomic(path, text)
        files.append(path)
        digests[path.name] = hashlib.sha256(text.encode()).hexdigest()
    manifest = {
        "generator": "terrain_speed.studies.course_gen",
        "seed": seed,
        "n": n,
        "params": dataclasses.asdict(p),
        "map_error": map_error,
        "files": digests,
    }
    body = json.dumps(manifest, indent=2, sort_keys=True)
    manifest["sha256"] = hashlib.sha256(body.encode()).hexdigest()
    write_atomic(out / MANIFEST_NAME, json.dumps(manifest, indent=2, sort_keys=True))
    return files


def verify_manifest(course_dir: str | Path) -> list[str]:
    """Returns one problem line per course file whose checksum no longer matches the manifest."""
    d = Path(course_dir)
    path = d / MANIFEST_NAME
    if not path.exists():
        return []
    try:
        manifest = json.loads(path.read_text())
        claimed = manifest.pop("sha256")
        body = json.dumps(manifest, indent=2, sort_keys=True)
    except (json.JSONDecodeError, KeyError, AttributeError):
        return [f"{path}: (file): corrupt manifest (not the JSON the generator writes)"]
    if hashlib.sha256(body.encode()).hexdigest() != claimed:
        return [f"{path}: sha256: checksum mismatch (corrupt or edited manifest)"]
    problems = []
    for name, digest in manifest["files"].items():
        f = d / name
        if f.exists() and hashlib.sha256(f.read_bytes()).hexdigest() != digest:
            problems.append(f"{f}: (file): sha256 differs from {path.name} (corrupt or edited)")
    return problems
