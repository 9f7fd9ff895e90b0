"""The project's own LAMMPS styles, compiled from ``src/`` against the installed ``lammps`` wheel and loaded with
``plugin load`` (issue 24: a per-contact DEM law).

Pair style ``msgran`` (``src/ms_granular.cpp``) and fix ``msgran/wall`` (``src/ms_wall.cpp``), one contact law
(``src/ms_law.cpp``) with the words of LAMMPS's ``pair_style granular``: ``jkr`` or ``hertz/material`` normal force,
``damping viscoelastic`` or ``viscoelastic/table`` (each contact takes eta from a table by its own normal closing
speed at first touch and keeps it while the contact lasts), ``tangential linear_nohistory`` or ``mindlin``, ``rolling
sds``, ``twisting sds``, ``detach lammps|fixed_grip``. :func:`build_plugin` compiles it once per LAMMPS version and
source (a cache folder), :func:`load_plugin` loads it into an :class:`~multiscale.lammps.Engine`, :func:`contacts`
reads the contacts it holds; a law's words come from :class:`multiscale.laws.ContactModel` (``install``). Units: the
engine's (DEM reduced units here).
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
from pathlib import Path

import numpy as np

from ..errors import MultiscaleError, ParameterError, check_int
from ..lammps import Engine, engine_info, lammps_path, load

#: Name of the pair style the plugin adds.
STYLE = "msgran"
#: Name of the fix style (flat wall, same contact law) the plugin adds.
WALL_STYLE = "msgran/wall"
#: Folder of the plugin's C++ sources (shipped with the package).
SOURCE_DIR = Path(__file__).resolve().parent / "src"
#: File name of the built plugin inside its cache folder.
LIBRARY_NAME = "msgran.so"
#: Compiler flags, besides include and library paths; part of the cache key. No -ffast-math and no -march (no FMA
#: contraction): the arithmetic stays IEEE and in source order, which the bit-for-bit agreement with LAMMPS's granular
#: models rests on; -fno-math-errno only lets sqrt inline (same results, ~1.4x faster).
CXX_FLAGS = ("-std=c++17", "-O3", "-fno-math-errno", "-fPIC", "-shared", "-DLAMMPS_SMALLBIG")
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
    processes building at once never see a partial library. About 5-8 s with g++ -O3 (2 cores).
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
        The instance; afterwards it knows pair style ``msgran`` and fix style ``msgran/wall``.

    Raises
    ------
    PluginError
        The build failed (:func:`build_plugin`) or, after loading, the instance still lacks one of the styles
        (``plugin load`` raises nothing when it fails; the message names the file and the LAMMPS version).
    multiscale.errors.LammpsError
        LAMMPS refused the command (e.g. a LAMMPS without the PLUGIN package).
    """
    path = build_plugin()
    command = f"plugin load {lammps_path('plugin', path)}"
    eng.command(command)

    def known() -> bool:
        return eng.has_style("pair", STYLE) and eng.has_style("fix", WALL_STYLE)

    if not known():
        # the plugin list is shared by every LAMMPS instance of a process: a load done by another live instance
        # makes LAMMPS ignore this one; unloading the shared entries and loading again registers them here too
        eng.command(f"plugin unload pair {STYLE}", f"plugin unload fix {WALL_STYLE}", command)
    if not known():
        raise PluginError(f"plugin load {path} did not add pair style {STYLE} and fix style {WALL_STYLE} to LAMMPS "
                          f"{engine_info()['lammps_version']} (see the LAMMPS log for why)")


#: Values of one contact slot (``src/ms_law.h``): the key (partner atom id of a pair; 1 for a wall contact, 0 empty),
#: eta, tangential displacement (3), rolling displacement (3), twisting angle, normal closing speed at first touch.
SLOT_VALUES = 10
#: Contacts one sphere may hold at once: ``pair_style msgran``'s default K.
DEFAULT_SLOTS = 16


def contacts(eng: Engine, wall_fix: str | None = None, slots: int = DEFAULT_SLOTS) -> dict:
    """The contacts the plugin's styles hold now, each with the closing speed it first touched at and its eta.

    Parameters
    ----------
    eng : multiscale.lammps.Engine
        An instance running pair style ``msgran`` (after at least one force evaluation).
    wall_fix : str or None, optional
        ID of a ``fix msgran/wall`` whose contacts to read too; None: pairs only.
    slots : int, optional
        The pair style's K (``pair_style msgran K``), 1 to 4096; default 16.

    Returns
    -------
    dict
        ``pairs`` (n, 2) int atom ids, i < j, one row per contact; ``pair_speed`` (n,) normal closing speed at
        first touch (engine velocity units, d/sqrt(d/g)); ``pair_eta`` (n,) its damping coefficient (1/(d
        sqrt(d/g))); ``wall`` (m,) ids of spheres touching the wall, ``wall_speed``, ``wall_eta`` alike.

    Raises
    ------
    multiscale.errors.LammpsError
        The instance holds no such per-atom arrays (no msgran pair style or wall fix).
    """
    k = check_int("slots", slots, 1, 4096)
    ids, rows = eng.gather_custom("msgran_history", SLOT_VALUES * k)
    rows = rows.reshape(len(ids), k, SLOT_VALUES)
    partner = rows[:, :, 0].astype(int)
    owner = np.broadcast_to(ids[:, None], partner.shape)
    keep = (partner > 0) & (owner < partner)  # each contact once, from its lower id
    out = {"pairs": np.stack([owner[keep], partner[keep]], axis=1), "pair_speed": rows[:, :, 9][keep],
           "pair_eta": rows[:, :, 1][keep]}
    if wall_fix is not None:
        wids, wall = eng.gather_custom(f"msgran_wall_{wall_fix}", SLOT_VALUES)
        touching = wall[:, 0] != 0.0
        out.update(wall=wids[touching], wall_speed=wall[touching, 9], wall_eta=wall[touching, 1])
    return out


__all__ = ["STYLE", "WALL_STYLE", "SOURCE_DIR", "LIBRARY_NAME", "CXX_FLAGS", "LINK_FLAGS", "PluginError",
           "lammps_version_string", "plugin_cache_dir", "build_plugin", "load_plugin", "SLOT_VALUES",
           "DEFAULT_SLOTS", "contacts"]
