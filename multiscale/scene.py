"""Scenes: what a pipeline run simulates and writes, loaded from TOML (``data/scenes/``). Unknown sections or keys are
refused, so a scene lists exactly the physics and outputs its question needs; a term that is not listed is not
simulated. Units: atomistic LJ (sigma, sigma/tau), mesoscale DEM reduced (d, d/sqrt(d/g))."""
from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from .errors import ParameterError, check_int, check_real

DEFAULT_SCENE = Path(__file__).resolve().parents[1] / "data" / "scenes" / "default.toml"

_ALLOWED = {
    "atomistic": {"radius", "velocities", "seeds", "thermostat_steps"},
    "bridge": {"yield_speed_meso"},
    "mesoscale": {"spheres", "clusters", "velocities", "fractal_dimension", "prefactor", "method"},
    "physics": {"adhesion", "wall_adhesion", "friction", "rolling", "twisting", "gravity"},
    "outputs": {"plots", "trajectories"},
}


@dataclass(frozen=True)
class Scene:
    """A validated scene (see the module docstring); ``source`` is the file it came from."""
    atomistic: dict
    bridge: dict
    mesoscale: dict
    physics: dict
    outputs: dict
    source: str = field(default="")


def load_scene(path: str | Path | None = None) -> Scene:
    """Read and check a TOML scene (default: ``data/scenes/default.toml``)."""
    path = DEFAULT_SCENE if path is None else Path(path)
    if not path.is_file():
        raise ParameterError("--scene", str(path), "an existing TOML scene file")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise ParameterError("--scene", str(path), f"valid TOML ({err})") from None
    for section, keys in data.items():
        if section not in _ALLOWED:
            raise ParameterError(f"[{section}]", section, f"one of the sections {', '.join(_ALLOWED)}")
        for key in keys:
            if key not in _ALLOWED[section]:
                raise ParameterError(f"{section}.{key}", keys[key], f"one of {', '.join(sorted(_ALLOWED[section]))}")
    a, m, p = data.get("atomistic", {}), data.get("mesoscale", {}), data.get("physics", {})
    check_real("atomistic.radius", a.get("radius", 6.5), 2.0, 60.0)
    for v in a.get("velocities", []):
        check_real("atomistic.velocities", v, 0.0, 20.0, lo_open=True)
    check_int("atomistic.seeds", a.get("seeds", 3), 1, 10_000)
    check_int("mesoscale.spheres", m.get("spheres", 200), 1, 10_000_000)
    check_int("mesoscale.clusters", m.get("clusters", 4), 1, 1_000_000)
    for v in m.get("velocities", []):
        check_real("mesoscale.velocities", v, 0.0, 1e4, lo_open=True)
    if p.get("gravity"):
        raise ParameterError("physics.gravity", p["gravity"], "absent or false: gravity is not implemented yet "
                             "(the report ignores it too)")
    if "friction" in p:
        check_real("physics.friction", p["friction"], 0.0, None)
    if not p.get("adhesion", True):
        raise ParameterError("physics.adhesion", False, "true: the bridge calibrates a JKR contact (a scene "
                             "without adhesion has no dissipation fit to hand over yet)")
    return Scene(a, data.get("bridge", {}), m, p, data.get("outputs", {}), str(path))
