"""The project's own LAMMPS styles, compiled from ``src/`` against the installed ``lammps`` wheel and loaded with
``plugin load`` (issue 24: a per-contact DEM law).

Pair style ``msgran`` (``src/ms_granular.cpp``): LAMMPS's ``pair granular`` JKR normal contact with viscoelastic
damping and no tangential force, except that each contact takes its damping coefficient eta from a table by its own
normal closing speed at first touch and keeps it while the contact lasts. :func:`build_plugin` compiles it once per
LAMMPS version and source (a cache folder), :func:`load_plugin` loads it into an :class:`~multiscale.lammps.Engine`
and :func:`msgran_commands` gives the LAMMPS commands of a law. Units: the engine's (DEM reduced units here).
"""
from __future__ import annotations

import hashlib
import os
import shlex
import shutil
import site
import subprocess
import sys
import tempfile
from importlib.metadata import PackageNotFoundError, distribution
from numbers import Real
from pathlib import Path

from ..errors import MultiscaleError, ParameterError, check_int, check_real
from ..lammps import Engine, engine_info, lammps_path, load, number

#: Name of the pair style the plugin adds.
STYLE = "msgran"
#: Folder of the plugin's C++ sources (shipped with the package).
SOURCE_DIR = Path(__file__).resolve().parent / "src"
#: File name of the built plugin inside its cache folder.
LIBRARY_NAME = "msgran.so"
#: Compiler flags, besides include and library paths; part of the cache key.
CXX_FLAGS = ("-std=c++17", "-O2", "-fPIC", "-shared", "-DLAMMPS_SMALLBIG")
#: Linker flags: LAMMPS from the wheel; ``nodelete`` keeps the code mapped when one LAMMPS instance unloads every
#: plugin as it closes (``plugin_clear``) while another still runs the style.
LINK_FLAGS = ("-l:liblammps.so.0", "-Wl,-z,nodelete")
_MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")
_COMPILE_TIMEOUT_S = 600


class PluginError(MultiscaleError, RuntimeError):
    """The plugin could not be built or loaded; the message names what is missing or what failed."""


def lammps_version_string(version: int) -> str:
    """LAMMPS's version string (``LAMMPS_VERSION``, e.g. ``"22 Jul 2025"``) from its numeric version.

    Parameters
    ----------
    version : int
        Numeric version YYYYMMDD, as ``lammps.version()`` gives it (e.g. 20250722).

    Returns
    -------
    str
        ``"<day> <Mon> <year>"``, the day without a leading zero; the plugin registers with it.

    Raises
    ------
    ParameterError
        ``version`` is not a date YYYYMMDD.
    """
    v = check_int("version", version, 19900101, 99991231)
    year, month, day = v // 10000, v // 100 % 100, v % 100
    if not (1 <= month <= 12 and 1 <= day <= 31):
        raise ParameterError("version", version, "a LAMMPS version date YYYYMMDD")
    return f"{day} {_MONTHS[month - 1]} {year}"


def plugin_cache_dir() -> Path:
    """Folder under which built plugins are kept.

    Returns
    -------
    pathlib.Path
        ``$MULTISCALE_PLUGIN_CACHE`` if set, else ``$XDG_CACHE_HOME/multiscale/plugins``, else
        ``~/.cache/multiscale/plugins`` (not created here).
    """
    if os.environ.get("MULTISCALE_PLUGIN_CACHE"):
        return Path(os.environ["MULTISCALE_PLUGIN_CACHE"]).expanduser()
    if os.environ.get("XDG_CACHE_HOME"):
        return Path(os.environ["XDG_CACHE_HOME"]).expanduser() / "multiscale" / "plugins"
    return Path.home() / ".cache" / "multiscale" / "plugins"


def _sources() -> list[Path]:
    files = sorted([*SOURCE_DIR.glob("*.cpp"), *SOURCE_DIR.glob("*.h")])
    if not any(f.suffix == ".cpp" for f in files):
        raise PluginError(f"no plugin source (*.cpp) in {SOURCE_DIR}: the package is incomplete")
    return files


def _source_key(files: list[Path], version: str) -> str:
    """sha256 (16 hex digits) of the sources' names and bytes, the flags and the version string."""
    h = hashlib.sha256()
    for f in files:
        h.update(f.name.encode() + b"\0" + f.read_bytes() + b"\0")
    h.update("\0".join([*CXX_FLAGS, *LINK_FLAGS, version]).encode())
    return h.hexdigest()[:16]


def _compiler() -> list[str]:
    """The C++ compiler command: ``$CXX`` (split like a shell word list) if set, else g++ or c++ on PATH."""
    cxx = os.environ.get("CXX", "").strip()
    if cxx:
        words = shlex.split(cxx)
        if shutil.which(words[0]) is None:
            raise PluginError(f"no C++ compiler: $CXX={cxx!r} names {words[0]!r}, which is not an executable "
                              "(set CXX to a C++17 compiler, or unset it to use g++ or c++ from PATH)")
        return words
    for name in ("g++", "c++"):
        found = shutil.which(name)
        if found:
            return [found]
    raise PluginError("no C++ compiler: $CXX is not set and neither g++ nor c++ is on PATH (install one, e.g. "
                      "apt-get install g++, or set CXX)")


def _mpi_include() -> Path:
    """Folder holding MPICH's ``mpi.h`` (pip's ``mpich`` puts it in ``<prefix>/include``)."""
    tried = [Path(r) / "include" for r in (sys.prefix, sys.base_prefix, site.getuserbase())]
    try:
        dist = distribution("mpich")
        tried += [Path(dist.locate_file(f)).resolve().parent for f in (dist.files or []) if f.name == "mpi.h"]
    except PackageNotFoundError:
        pass
    for folder in tried:
        if (folder / "mpi.h").is_file():
            return folder
    raise PluginError("missing header mpi.h (MPICH, pip install mpich); looked in " + ", ".join(map(str, tried)))


def _lammps_paths() -> tuple[Path, Path]:
    """(header folder, library folder) of the installed ``lammps`` wheel, both checked to exist."""
    wheel = Path(load().__file__).resolve().parent
    include = wheel / "include" / "lammps"
    if not (include / "pair.h").is_file():
        raise PluginError(f"missing LAMMPS header {include / 'pair.h'}: the lammps wheel ships no headers "
                          "(a LAMMPS built from source must install them)")
    if not (wheel / "liblammps.so.0").is_file():
        raise PluginError(f"missing LAMMPS library {wheel / 'liblammps.so.0'}")
    return include, wheel


def _compile(sources: list[Path], version: str, target: Path) -> None:
    """Compile ``sources`` into ``target`` through a temporary file in its folder, replaced atomically."""
    cxx = _compiler()
    include, libdir = _lammps_paths()
    mpi = _mpi_include()
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".msgran-", suffix=".so.tmp", dir=target.parent)
    os.close(fd)
    cmd = [*cxx, *CXX_FLAGS, f'-DMSGRAN_LAMMPS_VERSION="{version}"', f"-I{include}", f"-I{mpi}",
           *[str(s) for s in sources if s.suffix == ".cpp"], f"-L{libdir}", *LINK_FLAGS,
           f"-Wl,-rpath,{libdir}", "-o", tmp]
    try:
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=_COMPILE_TIMEOUT_S)
    except (OSError, subprocess.TimeoutExpired) as err:
        Path(tmp).unlink(missing_ok=True)
        raise PluginError(f"the C++ compiler {cxx[0]} could not build {target.name}: {err}") from err
    if res.returncode != 0:
        Path(tmp).unlink(missing_ok=True)
        tail = "\n".join((res.stderr or res.stdout).strip().splitlines()[-15:])
        raise PluginError(f"compiling {target.name} failed ({shlex.join(cmd)}):\n{tail}")
    os.chmod(tmp, 0o755)
    os.replace(tmp, target)


def build_plugin() -> Path:
    """Compile the plugin for the installed LAMMPS, or reuse the cached build.

    Returns
    -------
    pathlib.Path
        ``<cache>/<LAMMPS version>-<sha16>/msgran.so``: ``<cache>`` from :func:`plugin_cache_dir`, the version
        YYYYMMDD and the first 16 hex digits of the sha256 of the sources (and the compile flags).

    Raises
    ------
    PluginError
        No C++ compiler (``$CXX``, ``g++`` and ``c++`` tried), a missing LAMMPS header or library or ``mpi.h`` (the
        path looked for is named), or a compile failure (with the compiler's last lines).
    multiscale.errors.LammpsError
        LAMMPS cannot be started to read its version.

    Notes
    -----
    The compiler writes to a temporary file in the target folder that then replaces the target atomically, so
    processes building at once never see a partial library. About 2 s with g++ -O2.
    """
    numeric = int(engine_info()["lammps_version"])
    version = lammps_version_string(numeric)
    sources = _sources()
    target = plugin_cache_dir() / f"{numeric}-{_source_key(sources, version)}" / LIBRARY_NAME
    if not target.is_file():
        _compile(sources, version, target)
    return target


def load_plugin(eng: Engine) -> None:
    """Build the plugin if needed and load it into a LAMMPS instance (``plugin load``).

    Parameters
    ----------
    eng : multiscale.lammps.Engine
        The instance; afterwards it knows pair style ``msgran``.

    Raises
    ------
    PluginError
        The build failed (:func:`build_plugin`) or, after loading, the instance still lacks the style (``plugin
        load`` raises nothing when it fails; the message names the file and the LAMMPS version).
    multiscale.errors.LammpsError
        LAMMPS refused the command (e.g. a LAMMPS without the PLUGIN package).
    """
    path = build_plugin()
    command = f"plugin load {lammps_path('plugin', path)}"
    eng.command(command)
    if not eng.has_style("pair", STYLE):
        # the plugin list is shared by every LAMMPS instance of a process: a load done by another live instance
        # makes LAMMPS ignore this one; unloading the shared entry and loading again registers it here too
        eng.command(f"plugin unload pair {STYLE}", command)
    if not eng.has_style("pair", STYLE):
        raise PluginError(f"plugin load {path} did not add pair style {STYLE} to LAMMPS "
                          f"{engine_info()['lammps_version']} (see the LAMMPS log for why)")


def _numbers(name: str, values, lo: float, lo_open: bool) -> list[float]:
    if isinstance(values, (str, bytes, Real)) or not hasattr(values, "__iter__"):
        raise ParameterError(name, values, "a sequence of numbers")
    return [check_real(f"{name}[{i}]", x, lo, None, lo_open=lo_open) for i, x in enumerate(values)]


def msgran_commands(youngs_modulus: float, poisson: float, surface_energy: float, speeds, etas,
                    slots: int | None = None) -> list[str]:
    """LAMMPS commands for pair style ``msgran`` (after :func:`load_plugin`), values checked first.

    Parameters
    ----------
    youngs_modulus : float
        Young's modulus E > 0 of the spheres, in the engine's pressure units (m g/d^2 in DEM reduced units).
    poisson : float
        Poisson ratio nu in (-1, 0.5), dimensionless.
    surface_energy : float
        Surface energy gamma > 0 per surface (work of adhesion 2 gamma), as LAMMPS's ``jkr`` takes it, in energy
        per area (m g/d).
    speeds : sequence of float
        Closing speeds v_i > 0 of the eta table, strictly increasing, in velocity units (d/sqrt(d/g)).
    etas : sequence of float
        Damping coefficients eta_i >= 0, one per speed, in LAMMPS's viscoelastic units (1/(d sqrt(d/g))).
    slots : int or None, optional
        Contacts one sphere may hold at once, 1 to 4096; None keeps the style's default, 16.

    Returns
    -------
    list of str
        ``pair_style msgran``, ``pair_coeff * * E nu gamma N v_1 eta_1 ...`` and ``comm_modify vel yes``.

    Raises
    ------
    ParameterError
        A value out of its range (named with its allowed range), speeds not strictly increasing, or a table
        without entries or with a different number of etas and speeds.
    """
    e = check_real("youngs_modulus", youngs_modulus, 0.0, None, lo_open=True)
    nu = check_real("poisson", poisson, -1.0, 0.5, lo_open=True, hi_open=True)
    gamma = check_real("surface_energy", surface_energy, 0.0, None, lo_open=True)
    v = _numbers("speeds", speeds, 0.0, True)
    eta = _numbers("etas", etas, 0.0, False)
    if not v:
        raise ParameterError("speeds", speeds, "at least one speed > 0")
    if any(b <= a for a, b in zip(v, v[1:], strict=False)):
        raise ParameterError("speeds", speeds, "strictly increasing speeds > 0")
    if len(eta) != len(v):
        raise ParameterError("etas", etas, f"one eta >= 0 per speed ({len(v)} speeds)")
    style = f"pair_style {STYLE}" if slots is None else f"pair_style {STYLE} {check_int('slots', slots, 1, 4096)}"
    table = " ".join(f"{number(a)} {number(b)}" for a, b in zip(v, eta, strict=True))
    return [style, f"pair_coeff * * {number(e)} {number(nu)} {number(gamma)} {len(v)} {table}", "comm_modify vel yes"]


__all__ = ["STYLE", "SOURCE_DIR", "LIBRARY_NAME", "CXX_FLAGS", "LINK_FLAGS", "PluginError", "lammps_version_string",
           "plugin_cache_dir", "build_plugin", "load_plugin", "msgran_commands"]
