"""The msgran plugin (multiscale.plugin): pair style ``msgran`` and fix ``msgran/wall``. Its cached build and
loading; that with ``damping viscoelastic`` (or a flat eta table) it reproduces LAMMPS's ``pair granular`` and ``fix
wall/gran granular`` with the same words to round-off (binary and three-sphere impacts, a wall impact, a 216-sphere
pack with contacts in every state); that each contact takes the eta of its own closing speed; 1 vs 2 MPI ranks;
the fixed-grip JKR pull-off; restart; refusals. Small real LAMMPS runs, DEM reduced units."""
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest

import multiscale.plugin as plugin
from multiscale.atomistic.ranks import on_ranks
from multiscale.contact import jkr_force_at_overlap, jkr_pulloff_force, lammps_detach, thornton_ning_detach
from multiscale.errors import LammpsError, ParameterError
from multiscale.lammps import Engine, engine_info, lammps_path, new_instance, number
from multiscale.laws import ContactModel, DampingTable
from multiscale.mesoscale.material import REPORT_REGIME
from multiscale.plugin import PluginError, build_plugin, load_plugin, plugin_cache_dir
from plugin_words import law_words, msgran_commands

E, NU, GAMMA = REPORT_REGIME.youngs_modulus, REPORT_REGIME.poisson, REPORT_REGIME.surface_energy
DT = 2e-4        # time step, sqrt(d/g): about 50 steps per contact at v = 5
GAP = 0.002      # initial surface gap of each pair, d
COLUMNS = 5      # per pair: z and vz of both spheres, fz of the lower one
RTOL = 1e-10


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """A plugin cache of this module's own (never the user's), holding one build."""
    folder = tmp_path_factory.mktemp("plugin_cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("MULTISCALE_PLUGIN_CACHE", str(folder))
        mp.delenv("CXX", raising=False)
        build_plugin()
        yield folder


def _impacts(law: list[str], speeds, steps: int, use_plugin: bool, offset: float = 0.0) -> np.ndarray:
    """Impacts of identical spheres (d = 1, m = 1) closing along z, one pair per speed, the pairs 3 d apart along x
    (never touching each other), the upper sphere ``offset`` (d) along x (0: head-on); every step's z, vz of both
    spheres and fz of the lower one, shape (steps, pairs, 5)."""
    eng = Engine(new_instance(), "msgran test")
    try:
        eng.command("units lj", "atom_style sphere", "atom_modify map array", "boundary m m m",
                    f"region box block -2 {3 * len(speeds)} -2 2 -2 4", "create_box 1 box")
        for k in range(len(speeds)):
            eng.command(f"create_atoms 1 single {3 * k} 0 0 units box",
                        f"create_atoms 1 single {number(3 * k + offset)} 0 {number(1.0 + GAP)} units box")
        eng.command("set type 1 diameter 1.0", f"set type 1 density {number(6.0 / math.pi)}")
        if use_plugin:
            load_plugin(eng)
        eng.command(*law, "neighbor 0.1 bin", "neigh_modify delay 0 every 1 check yes")
        values = []
        for k, u in enumerate(speeds):
            lo, hi = 2 * k + 1, 2 * k + 2
            eng.command(f"set atom {lo} vz {number(0.5 * u)}", f"set atom {hi} vz {number(-0.5 * u)}")
            for name, expr in (("z", f"z[{lo}]"), ("Z", f"z[{hi}]"), ("v", f"vz[{lo}]"), ("V", f"vz[{hi}]"),
                               ("f", f"fz[{lo}]")):
                eng.command(f"variable {name}{k} equal {expr}")
                values.append(f"v_{name}{k}")
        eng.command("fix integrate all nve/sphere", f"timestep {number(DT)}",
                    f"fix rec all vector 1 {' '.join(values)}", f"run {steps}")
        return eng.fix_rows("rec", 0, steps, COLUMNS * len(speeds)).reshape(steps, len(speeds), COLUMNS)
    finally:
        eng.close()


def _granular(eta: float) -> list[str]:
    return ContactModel.from_material(REPORT_REGIME, damping=eta).pair_commands()


def _table_law(speeds, etas) -> list[str]:
    """msgran with the JKR law of the report regime, no friction, eta from the table."""
    return msgran_commands(law_words(E, NU, GAMMA, table=(speeds, etas), tangential="linear_nohistory"))


def _contact_steps(rows: np.ndarray) -> np.ndarray:
    """Steps with a contact force on the lower sphere (one pair's rows)."""
    return np.nonzero(rows[:, 4] != 0.0)[0]


# --- build and cache -------------------------------------------------------------------------------------------------

def test_the_build_is_cached_by_lammps_version_and_source(cache, monkeypatch):
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    path = build_plugin()
    assert path.name == "msgran.so" and path.parent.parent == cache and path.is_file()
    assert re.fullmatch(rf"{engine_info()['lammps_version']}-[0-9a-f]{{16}}", path.parent.name)
    stamp = path.stat().st_mtime_ns
    monkeypatch.setenv("CXX", "/nonexistent/compiler")  # a second build must not compile at all
    assert build_plugin() == path and path.stat().st_mtime_ns == stamp
    assert not list(path.parent.glob(".msgran-*"))  # no temporary file left behind


def test_the_cache_folder_follows_the_environment(tmp_path, monkeypatch):
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(tmp_path / "mine"))
    assert plugin_cache_dir() == tmp_path / "mine"
    monkeypatch.delenv("MULTISCALE_PLUGIN_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert plugin_cache_dir() == tmp_path / "xdg" / "multiscale" / "plugins"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert plugin_cache_dir() == tmp_path / "home" / ".cache" / "multiscale" / "plugins"


def test_a_missing_compiler_is_named(tmp_path, monkeypatch):
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(tmp_path / "empty"))
    monkeypatch.setenv("CXX", "/nonexistent/compiler")
    with pytest.raises(PluginError, match="no C\\+\\+ compiler.*/nonexistent/compiler"):
        build_plugin()
    assert not list((tmp_path / "empty").rglob("*.so"))


def test_a_compile_failure_shows_the_compilers_words(tmp_path, monkeypatch):
    broken = tmp_path / "src"
    broken.mkdir()
    (broken / "broken.cpp").write_text("this is not C++\n")
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(plugin, "SOURCE_DIR", broken)
    with pytest.raises(PluginError, match="(?s)compiling msgran.so failed.*error"):
        build_plugin()
    assert not list((tmp_path / "cache").rglob("*.so*"))  # the temporary file is removed too


def test_the_version_string_is_lammps_own():
    assert plugin.lammps_version_string(20250722) == "22 Jul 2025"
    assert plugin.lammps_version_string(20230802) == "2 Aug 2023"
    with pytest.raises(ParameterError, match="version"):
        plugin.lammps_version_string(20251350)


# --- loading ---------------------------------------------------------------------------------------------------------

def test_the_style_loads_and_is_known(cache, monkeypatch, tmp_path):
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    log = tmp_path / "log.lammps"
    with Engine(new_instance(log), "plugin load") as eng:
        # the plugin list is per process: a fresh instance lacks the styles unless another test loaded them
        loaded_before = eng.has_style("pair", "msgran")
        assert eng.has_style("fix", "msgran/wall") == loaded_before
        load_plugin(eng)
        assert eng.has_style("pair", "msgran") and eng.has_style("fix", "msgran/wall")
        load_plugin(eng)  # a second load into the same instance is harmless
        assert eng.has_style("pair", "msgran") and eng.has_style("fix", "msgran/wall")
    text = log.read_text()
    assert "Loading plugin: msgran" in text or loaded_before
    assert "compiled for LAMMPS version" not in text  # registered with the running LAMMPS's own version string


def _one_pair(law: list[str]) -> Engine:
    """A sphere pair closing at 0.5 with the msgran ``law``, run 100 steps (the caller closes it)."""
    eng = Engine(new_instance(), "one pair")
    eng.command("units lj", "atom_style sphere", "atom_modify map array", "boundary m m m",
                "region box block -2 2 -2 2 -2 4", "create_box 1 box",
                "create_atoms 1 single 0 0 0 units box", f"create_atoms 1 single 0 0 {number(1.0 + GAP)} units box",
                "set type 1 diameter 1.0", f"set type 1 density {number(6.0 / math.pi)}")
    load_plugin(eng)
    eng.command(*law, "set atom 1 vz 0.25", "set atom 2 vz -0.25", "fix integrate all nve/sphere",
                f"timestep {number(DT)}", "run 100")
    return eng


def test_two_live_instances_can_use_the_style_and_one_may_close_first(cache, monkeypatch):
    """Plugins are shared by every LAMMPS instance of a process and one closing unloads them all: an instance still
    running the style must go on (the library stays mapped) and give what an instance alone gives."""
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    law = _table_law([1.0], [50.0])
    with _one_pair(law) as alone:
        alone.command("run 100")
        expected = alone.gather("v")
    engines = []
    try:
        engines += [_one_pair(law), _one_pair(law)]
        engines.pop(0).close()
        engines[0].command("run 100")
        assert np.array_equal(engines[0].gather("v"), expected)
        with _one_pair(law) as third:  # and a new instance still gets the style
            assert third.has_style("pair", "msgran")
    finally:
        for eng in engines:
            eng.close()


# --- physics: one-entry table and per-contact eta (JKR, no friction) ------------------------------------------------

@pytest.mark.parametrize("speed, outcome, offset", [(0.5, "sticks", 0.0), (1.5, "detaches", 0.0),
                                                   (5.0, "detaches", 0.0), (5.0, "detaches", 0.3)])
def test_a_one_entry_table_is_pair_granular_jkr_viscoelastic(cache, monkeypatch, speed, outcome, offset):
    """Every step's z and vz of both spheres agree to 1e-10 of their largest magnitude, the contact starts and
    ends at the same step, and a detaching contact ends in tension (JKR pull-off). The oblique case (offset 0.3 d)
    checks the normal the damping is projected on (a half-step normal differs by 4e-7 there)."""
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    eta, steps = 50.0, 3000
    ref = _impacts(_granular(eta), [speed], steps, False, offset)[:, 0]
    ours = _impacts(_table_law([1.0], [eta]), [speed], steps, True, offset)[:, 0]
    scale = np.abs(ref[:, :4]).max(axis=0)
    assert (np.abs(ours[:, :4] - ref[:, :4]).max(axis=0) <= RTOL * scale).all()
    touch_ref, touch_ours = _contact_steps(ref), _contact_steps(ours)
    assert touch_ref.size > 10 and np.array_equal(touch_ref, touch_ours)
    stuck = touch_ref[-1] == steps - 1
    assert stuck == (outcome == "sticks")
    if not stuck:
        last = touch_ref[-1]
        assert ref[last, 4] > 0.0 and ours[last, 4] > 0.0  # the lower sphere pulled up: tension at break
        assert offset or ours[last, 1] - ours[last, 0] > 1.0  # head-on: centres beyond contact, in tension
        assert (ours[last + 1:, 4] == 0.0).all()


def test_each_contact_keeps_the_eta_of_its_own_closing_speed(cache, monkeypatch):
    """Three pairs in one run close at u = 0.2 (below the table: eta_1), 1.0 (between: interpolated in log u) and
    5 (above: eta_N); each follows a single-pair pair granular run at eta = table(u), and not one at another eta."""
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    table = DampingTable((0.3, 3.0), (10.0, 80.0))
    speeds, steps = (0.2, 1.0, 5.0), 1500
    ours = _impacts(_table_law(table.speeds, table.coefficients), speeds, steps, True)
    for k, u in enumerate(speeds):
        eta = table.at(u)
        ref = _impacts(_granular(eta), [u], steps, False)[:, 0]
        final_ours, final_ref = ours[-1, k, 2] - ours[-1, k, 3], ref[-1, 2] - ref[-1, 3]
        assert abs(final_ours - final_ref) <= RTOL * u, (u, eta, final_ours, final_ref)
        assert np.array_equal(_contact_steps(ours[:, k]), _contact_steps(ref))
        other = _impacts(_granular(table.coefficients[0] if k else table.coefficients[-1]), [u], steps, False)[:, 0]
        assert abs((other[-1, 2] - other[-1, 3]) - final_ref) > 1e-6 * u  # the test can tell the etas apart
    assert table.at(1.0) not in table.coefficients  # the middle pair's eta is an interpolated one


# --- physics: the full law against LAMMPS's granular models ------------------------------------------------------

#: Laws of the comparisons: (name, LAMMPS words, msgran words). eta_n0 = 20; "table" laws give msgran the same eta
#: as a one-entry table (eta_n0 = 0 there), the others the very same words.
_JKR = f"jkr {number(E)} 20 {number(NU)} {number(GAMMA)}"
_JKR0 = f"jkr {number(E)} 0 {number(NU)} {number(GAMMA)}"
_HERTZ = f"hertz/material {number(E)} 20 {number(NU)}"
_ROLL_TWIST = "rolling sds 2000 5 0.05 twisting sds 1000 2 0.02"
LAWS = [
    ("jkr nohistory", f"{_JKR} damping viscoelastic tangential linear_nohistory 0.5 0.3", None),
    ("jkr mindlin table", f"{_JKR} damping viscoelastic tangential mindlin NULL 0.5 0.3",
     f"{_JKR0} damping viscoelastic/table 1 1.0 20 tangential mindlin NULL 0.5 0.3"),
    ("jkr mindlin rolling twisting", f"{_JKR} damping viscoelastic tangential mindlin NULL 0.5 0.3 {_ROLL_TWIST}",
     None),
    ("jkr sliding at the limits", f"{_JKR} damping viscoelastic tangential mindlin 4e5 0.5 0.01 "
     "rolling sds 2000 5 0.002 twisting sds 1000 2 0.001", None),
    ("hertz mindlin rolling", f"{_HERTZ} damping viscoelastic tangential mindlin NULL 0.5 0.3 {_ROLL_TWIST}", None),
]


def _spheres(eng: Engine, spheres, box: str = "-3 3 -3 3 -3 4", periodic: bool = False) -> None:
    """Spheres (x, y, z, d, vx, vy, vz, wx, wy, wz) of density 6/pi in a new box (``units lj``)."""
    eng.command("units lj", "atom_style sphere", "atom_modify map array",
                f"boundary {'p p p' if periodic else 'm m m'}", f"region box block {box}", "create_box 1 box")
    for s in spheres:
        eng.command(f"create_atoms 1 single {number(s[0])} {number(s[1])} {number(s[2])} units box")
    for k, s in enumerate(spheres):
        eng.command(f"set atom {k + 1} diameter {number(s[3])} density {number(6.0 / math.pi)} "
                    f"vx {number(s[4])} vy {number(s[5])} vz {number(s[6])} "
                    f"omega {number(s[7])} {number(s[8])} {number(s[9])}")


def _pair_cmds(style: str, words: str) -> list[str]:
    return [f"pair_style {style}", f"pair_coeff * * {words}", "comm_modify vel yes"]


def _stepper(spheres, cmds, box="-3 3 -3 3 -3 4", periodic=False, neigh=("neighbor 0.3 bin",
             "neigh_modify delay 0 every 1 check yes"), dt=DT) -> Engine:
    eng = Engine(new_instance(), "msgran comparison")
    _spheres(eng, spheres, box, periodic)
    load_plugin(eng)
    eng.command(*cmds, *neigh, "fix integrate all nve/sphere", f"timestep {number(dt)}", "run 0")
    return eng


def _state(eng: Engine) -> np.ndarray:
    """x, v, omega, f, torque of every atom: shape (atoms, 5, 3)."""
    return np.stack([eng.gather(q) for q in ("x", "v", "omega", "f", "torque")], axis=1)


def _side_by_side(a: Engine, b: Engine, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Both engines stepped together, one step per ``run 1`` (history continues: pre no); every step's state."""
    sa, sb = [], []
    for _ in range(steps):
        a.command("run 1 pre no post no")
        b.command("run 1 pre no post no")
        sa.append(_state(a))
        sb.append(_state(b))
    return np.array(sa), np.array(sb)


def _force_torque_error(ref: np.ndarray, ours: np.ndarray) -> tuple[float, float]:
    """max over steps of |F_ours - F_ref| / |F_ref| (norms over all atoms), same for the torques."""
    out = []
    for q in (3, 4):
        num = np.linalg.norm((ours[:, :, q] - ref[:, :, q]).reshape(len(ref), -1), axis=1)
        den = np.linalg.norm(ref[:, :, q].reshape(len(ref), -1), axis=1)
        live = den > 0
        out.append(float((num[live] / den[live]).max()) if live.any() else 0.0)
    return out[0], out[1]


def _trajectory_error(ref: np.ndarray, ours: np.ndarray) -> float:
    """max over x, v, omega of |ours - ref| / (largest |ref| of that quantity)."""
    return max(float(np.abs(ours[:, :, q] - ref[:, :, q]).max() / np.abs(ref[:, :, q]).max()) for q in (0, 1, 2))


TWO = [(0, 0, 0, 1.0, 0.05, 0, 0.25, 0.3, -1, 2), (0.3, 0.1, 1.004, 1.0, -0.2, 0, -0.5, 1, 0, -1)]
THREE = [*TWO, (-0.6, 0.2, -0.9, 1.0, 0.3, -0.1, 0.4, -1, 2, 0.5)]
MEASURED: dict = {}


@pytest.mark.parametrize("name, ref_words, our_words", LAWS, ids=[law[0] for law in LAWS])
@pytest.mark.parametrize("spheres", [TWO, THREE], ids=["binary", "three"])
def test_impacts_follow_pair_granular(cache, monkeypatch, name, ref_words, our_words, spheres):
    """Oblique, spinning impacts (JKR: the spheres stick in tension; Hertz: they part): every step's forces and
    torques within 1e-12 (relative, norms over the atoms), x, v and omega within 1e-10 of their scale."""
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    a = _stepper(spheres, _pair_cmds("granular", ref_words))
    b = _stepper(spheres, _pair_cmds("msgran", our_words or ref_words))
    try:
        ref, ours = _side_by_side(a, b, 600)
    finally:
        a.close()
        b.close()
    ef, et = _force_torque_error(ref, ours)
    ex = _trajectory_error(ref, ours)
    MEASURED[f"impact {name} {len(spheres)}"] = (ef, et, ex)
    assert (np.linalg.norm(ref[:, :, 3], axis=2) > 0).sum() > 100  # in contact for many steps
    assert ef <= 1e-12 and et <= 1e-12 and ex <= RTOL, (ef, et, ex)


WALL_CASES = [(0.1, 0.503, -0.5, 0.3, (1, -2, 3)), (0.0, 0.502, -5.0, 1.0, (0, 3, 1))]


@pytest.mark.parametrize("name, ref_words, our_words", LAWS, ids=[law[0] for law in LAWS])
@pytest.mark.parametrize("case", WALL_CASES, ids=["slow", "fast"])
def test_a_wall_impact_follows_fix_wall_gran(cache, monkeypatch, name, ref_words, our_words, case):
    """A spinning sphere hitting the zplane wall z = 0 obliquely, slowly (JKR: it sticks) or fast (it bounces
    off): forces and torques within 1e-12, trajectory within 1e-10 of fix wall/gran granular with the same words."""
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    x, z, vz, vx, w = case
    sphere = [(x, 0.0, z, 1.0, vx, 0.0, vz, *w)]
    a = _stepper(sphere, [f"fix wall all wall/gran granular {ref_words} zplane 0 NULL"])
    b = _stepper(sphere, [f"fix wall all msgran/wall granular {our_words or ref_words} zplane 0 NULL"])
    try:
        ref, ours = _side_by_side(a, b, 600)
    finally:
        a.close()
        b.close()
    ef, et = _force_torque_error(ref, ours)
    ex = _trajectory_error(ref, ours)
    MEASURED[f"wall {name} {case[2]}"] = (ef, et, ex)
    touching = np.linalg.norm(ref[:, 0, 3], axis=1) > 0
    assert touching.sum() > 20
    if vz < -1.0:
        assert not touching[-1]  # bounced off: it left the wall
    assert ef <= 1e-12 and et <= 1e-12 and ex <= RTOL, (ef, et, ex)


def test_each_wall_contact_keeps_the_eta_of_its_own_closing_speed(cache, monkeypatch):
    """Two spheres hit the wall in one run at u = 0.2 (below the table) and 1.0 (interpolated); each follows a
    single-sphere fix wall/gran run at eta = table(u) to 1e-10 (x, v, omega)."""
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    table = DampingTable((0.3, 3.0), (10.0, 80.0))
    tail = "tangential mindlin NULL 0.5 0.3 rolling sds 2000 5 0.05"
    ours_words = f"{_JKR0} damping viscoelastic/table 2 0.3 10 3 80 {tail}"
    spheres = [(0.0, 0.0, 0.502, 1.0, 0.05, 0, -0.2, 0, 1, 0), (2.0, 0.0, 0.502, 1.0, 0.1, 0, -1.0, 1, 0, 0)]
    ours = _stepper(spheres, [f"fix wall all msgran/wall granular {ours_words} zplane 0 NULL"])
    try:
        rows = []
        for _ in range(800):
            ours.command("run 1 pre no post no")
            rows.append(_state(ours))
        mine = np.array(rows)
    finally:
        ours.close()
    for k, sphere in enumerate(spheres):
        eta = table.at(-sphere[6])
        ref_words = f"jkr {number(E)} {number(eta)} {number(NU)} {number(GAMMA)} damping viscoelastic {tail}"
        ref_eng = _stepper([sphere], [f"fix wall all wall/gran granular {ref_words} zplane 0 NULL"])
        try:
            rows = []
            for _ in range(800):
                ref_eng.command("run 1 pre no post no")
                rows.append(_state(ref_eng))
            ref = np.array(rows)
        finally:
            ref_eng.close()
        err = _trajectory_error(ref, mine[:, k:k + 1])
        MEASURED[f"wall table u={-sphere[6]}"] = err
        assert err <= RTOL, (k, err)


def _pack(n: int = 6, seed: int = 1) -> list[tuple]:
    """n^3 spheres, d in [0.96, 1.04], on a jittered cubic lattice of spacing 1 in a periodic box n d wide, with
    random velocities (sd 1) and spins (sd 2): every contact state appears within a few hundred steps."""
    rng = np.random.default_rng(seed)
    grid = np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), -1).reshape(-1, 3) + 0.5
    x = grid + rng.uniform(-0.03, 0.03, grid.shape)
    d = rng.uniform(0.96, 1.04, len(x))
    v = rng.normal(0.0, 1.0, x.shape)
    w = rng.normal(0.0, 2.0, x.shape)
    return [(*x[k], d[k], *v[k], *w[k]) for k in range(len(x))]


def _jkr_radius(reff, dR, emix):
    """JKR contact radius (same closed form as the style) for the state counts."""
    r2, dr2 = reff * reff, dR * dR
    t0 = GAMMA * GAMMA * r2 * r2 * emix
    t1 = 27 * np.pi ** 2 * t0
    t2 = 8.0 * dR * dr2 * emix ** 3
    t4 = np.cbrt(t1 + t2 + 3 * np.sqrt(3) * np.pi * np.sqrt(np.maximum(0, t0 * (t1 + 2 * t2))))
    t5 = 4.0 * dr2 * emix / t4 + t4 / emix
    t6 = np.sqrt(np.maximum(0, 2 * dR + t5))
    return (t6 + np.sqrt(np.maximum(0, 4 * dR - t5 + 6 * np.sqrt(6) * GAMMA * np.pi * r2 / (emix * t6)))) / np.sqrt(6)


def _contact_states(eng: Engine, box: float) -> dict:
    """Counts of the contacts (from msgran's slots) by state, at the current positions and velocities (what the
    next force evaluation sees): loading / unloading (overlap > 0, closing / opening), tension (overlap < 0, kept),
    and tangential / rolling / twisting resistance at (>= 0.999 of) and below its Coulomb limit."""
    x, v, w = eng.gather("x"), eng.gather("v"), eng.gather("omega")
    rad, m = eng.gather("radius", 1)[:, 0], eng.gather("rmass", 1)[:, 0]
    slots = np.array(eng.lmp.gather("d2_msgran_history", 1, 9 * 16)).reshape(len(x), 16, 9)
    emix = 1.0 / (2 * (1 - NU * NU) / E)
    gmix = 1.0 / (4 * (2 - NU) * (1 + NU) / E)
    counts = dict(loading=0, unloading=0, tension=0, sliding=0, sticking=0, rolling_limit=0, rolling_below=0,
                  twisting_limit=0, twisting_below=0)
    for i in range(len(x)):
        for s in slots[i]:
            if s[0] == 0:
                continue
            j = int(s[0]) - 1
            dx = x[i] - x[j]
            dx -= box * np.round(dx / box)
            r = np.linalg.norm(dx)
            n = dx / r
            reff = rad[i] * rad[j] / (rad[i] + rad[j])
            meff = m[i] * m[j] / (m[i] + m[j])
            delta = rad[i] + rad[j] - r
            vr = v[i] - v[j]
            vn = vr @ n
            a = _jkr_radius(reff, delta * reff, emix)
            fne = 4 * emix * a ** 3 / (3 * reff) - 2 * np.pi * a * a * np.sqrt(4 * GAMMA * emix / (np.pi * a))
            fncrit = abs(fne + 6 * np.pi * GAMMA * reff)
            damp = s[1] * meff * a
            vtr = vr - vn * n - np.cross(rad[i] * w[i] + rad[j] * w[j], n)
            ft = np.linalg.norm(-8 * gmix * a * s[2:5] - 0.5 * damp * vtr)
            fr = np.linalg.norm(-2000 * s[5:8] - 5 * reff * np.cross(w[i] - w[j], n))
            mt = abs(-1000 * s[8] - 2 * (w[i] - w[j]) @ n)
            counts["tension" if delta < 0 else "loading" if vn < 0 else "unloading"] += 1
            counts["sliding" if ft >= 0.999 * 0.3 * fncrit else "sticking"] += 1
            counts["rolling_limit" if fr >= 0.999 * 0.05 * fncrit else "rolling_below"] += 1
            counts["twisting_limit" if mt >= 0.999 * 0.02 * fncrit else "twisting_below"] += 1
    return counts


def test_a_216_sphere_pack_follows_pair_granular_in_every_contact_state(cache, monkeypatch):
    """216 colliding spheres (JKR, Mindlin with friction, SDS rolling and twisting), both styles stepped together
    for 200 steps from the same state with the same integrator, so the contact history builds identically (one
    neighbour list for the whole window: LAMMPS never swaps a pair's order, see ms_granular.cpp); every step's
    forces and torques within 1e-12 of pair granular's (relative, norms over all atoms; only the order of the
    per-atom sums differs), and a last force evaluation (run 0) on the same positions, velocities, spins and
    history where every contact state is present."""
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    words = f"{_JKR} damping viscoelastic tangential mindlin NULL 0.5 0.3 {_ROLL_TWIST}"
    pack, neigh = _pack(), ("neighbor 0.5 bin", "neigh_modify once yes")
    a = _stepper(pack, _pair_cmds("granular", words), box="0 6 0 6 0 6", periodic=True, neigh=neigh)
    b = _stepper(pack, _pair_cmds("msgran", words), box="0 6 0 6 0 6", periodic=True, neigh=neigh)
    try:
        ref, ours = _side_by_side(a, b, 200)
        counts = _contact_states(b, 6.0)
        a.command("run 0 pre no post no")  # pre no: no neighbour-list rebuild, which could swap a pair's order
        b.command("run 0 pre no post no")
        last_ref, last_ours = _state(a)[None], _state(b)[None]
    finally:
        a.close()
        b.close()
    ef, et = _force_torque_error(ref, ours)
    ef0, et0 = _force_torque_error(last_ref, last_ours)
    MEASURED["pack"] = (ef, et, ef0, et0, counts)
    assert all(c >= 5 for c in counts.values()), counts
    assert max(ef, et, ef0, et0) <= 1e-12, (ef, et, ef0, et0)


# --- MPI ranks -------------------------------------------------------------------------------------------------------

def pack_on_ranks(cache: str, steps: int) -> np.ndarray:
    """The 216-sphere pack run ``steps`` steps with msgran (re-neighbouring, atoms changing rank): x, v, omega by
    atom ID (a module-level function: it runs on every rank of ``mpiexec``)."""
    os.environ["MULTISCALE_PLUGIN_CACHE"] = cache
    words = f"{_JKR0} damping viscoelastic/table 2 0.5 10 3 40 tangential mindlin NULL 0.5 0.3 {_ROLL_TWIST}"
    eng = Engine(new_instance(), "msgran on ranks")
    try:
        _spheres(eng, _pack(), "0 6 0 6 0 6", periodic=True)
        load_plugin(eng)
        eng.command(*msgran_commands(words), "neighbor 0.1 bin", "neigh_modify delay 0 every 1 check yes",
                    "fix integrate all nve/sphere", f"timestep {number(DT)}", f"run {steps}")
        assert eng.lmp.extract_setting("world_size") == (1 if os.environ.get("PMI_RANK") is None else 2)
        return np.stack([eng.gather(q) for q in ("x", "v", "omega")], axis=1)
    finally:
        eng.close()


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="two MPI ranks need two cores")
def test_two_ranks_give_the_one_rank_run(cache, monkeypatch):
    """Same pack, 1 and 2 MPI ranks (mpiexec of the lammps[mpi] wheel): atoms cross ranks mid-contact and their
    slots travel with them; x, v, omega agree to 1e-10 of their scale (only the order of per-atom sums differs)."""
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(Path(__file__).parent), os.environ.get("PYTHONPATH", "")]))
    one = pack_on_ranks(str(cache), 400)
    two = on_ranks(2, pack_on_ranks, str(cache), 400)
    err = max(float(np.abs(two[:, q] - one[:, q]).max() / np.abs(one[:, q]).max()) for q in range(3))
    MEASURED["ranks"] = err
    assert err <= RTOL, err


# --- fixed grip ------------------------------------------------------------------------------------------------------

def _pull_off(detach: str, speed: float = 0.02, steps: int = 3000, dt: float = 1e-4) -> np.ndarray:
    """Sphere 2 (d = 1) pulled at constant speed along z off sphere 1 (d = 1, held), no damping and no friction:
    every step's (overlap, force on sphere 1 along z)."""
    words = law_words(E, NU, GAMMA, detach=detach)
    eng = Engine(new_instance(), "pull-off")
    try:
        _spheres(eng, [(0, 0, 0, 1.0, 0, 0, 0, 0, 0, 0), (0, 0, 0.998, 1.0, 0, 0, 0, 0, 0, 0)])
        load_plugin(eng)
        eng.command(*msgran_commands(words), "neighbor 0.1 bin", "group top id 2",
                    f"fix pull top move linear 0 0 {number(speed)}", f"timestep {number(dt)}",
                    "variable olap equal 1.0-(z[2]-z[1])", "variable fz equal fz[1]",
                    "fix rec all vector 1 v_olap v_fz", f"run {steps}")
        return eng.fix_rows("rec", 0, steps, 2)
    finally:
        eng.close()


def test_fixed_grip_follows_the_displacement_controlled_jkr_curve_to_the_end_of_its_stable_branch(cache,
                                                                                                  monkeypatch):
    """detach fixed_grip: F(delta) is the analytic companion's JKR curve (multiscale.contact.jkr_force_at_overlap,
    to 1e-6 of the pull-off force F_c = 3 pi gamma R*) all the way, and the contact breaks at the companion's
    fixed-grip point (thornton_ning_detach: delta = -3^(2/3) delta_c, F = -5/9 F_c); detach lammps breaks at the
    companion's LAMMPS point (lammps_detach: -delta_c)."""
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    contact, speed, dt = REPORT_REGIME.pair_contact(), 0.02, 1e-4
    fc = jkr_pulloff_force(contact)
    grip, lammps = thornton_ning_detach(contact), lammps_detach(contact)
    step = speed * dt
    for detach, end in (("fixed_grip", grip.overlap), ("lammps", lammps.overlap)):
        rows = _pull_off(detach, speed, 5000, dt)
        touching = rows[:, 1] != 0.0
        last = np.nonzero(touching)[0][-1]
        assert touching[:last + 1].all() and not touching[last + 1:].any()
        olap = rows[:last + 1, 0]
        assert end - 2 * step < olap[-1] <= end + 2 * step, (detach, olap[-1], end)
        # the force on sphere 1 is minus the contact force on sphere 2: +F (repulsion pushes 1 down: fz < 0)
        force = -rows[:last + 1, 1]
        keep = olap > grip.overlap * (1 - 1e-4)  # the last 1e-4 of the branch: a is ill-conditioned
        err = float(np.abs(force[keep] - jkr_force_at_overlap(contact, olap[keep])).max() / fc)
        MEASURED[f"pull-off {detach}"] = (err, olap[-1] / -lammps.overlap, force[-1] / fc)
        assert err <= 1e-6, (detach, err)
    assert MEASURED["pull-off fixed_grip"][2] == pytest.approx(grip.force / fc, abs=5e-2)  # -5/9


# --- restart ---------------------------------------------------------------------------------------------------------

def _restart_case(tmp_path, split: bool, forget: bool = False) -> np.ndarray:
    """Two spheres (pair) and one sphere on the wall, sticking after an oblique spinning impact, 300 steps, then
    300 more either in the same instance (``split``: a second run; ``forget``: with the pair style and wall fix
    given anew, which empties their slots) or after write_restart / read_restart in a new instance with the styles
    given again; x, v, omega at the end."""
    words = f"{_JKR0} damping viscoelastic/table 2 0.5 10 3 40 tangential mindlin NULL 0.5 0.3 {_ROLL_TWIST}"
    spheres = [*TWO, (2.0, 0.0, -1.997, 1.0, 0.3, 0, -0.5, 1, -2, 3)]
    styles = [*msgran_commands(words), f"fix wall all msgran/wall granular {words} zplane -2.5 NULL",
              "neighbor 0.3 bin", "fix integrate all nve/sphere", f"timestep {number(DT)}"]
    eng = Engine(new_instance(), "restart")
    try:
        _spheres(eng, spheres)
        load_plugin(eng)
        eng.command(*styles, "run 300")
        if split:
            if forget:
                eng.command("unfix wall", "pair_style msgran 8", *styles[1:2], *styles[3:4])
            eng.command("run 300")
            return np.stack([eng.gather(q) for q in ("x", "v", "omega")], axis=1)
        eng.command(f"write_restart {lammps_path('restart', tmp_path / 'state.restart')}")
    finally:
        eng.close()
    eng = Engine(new_instance(), "read restart")
    try:
        load_plugin(eng)
        eng.command(f"read_restart {lammps_path('restart', tmp_path / 'state.restart')}", *styles, "run 300")
        return np.stack([eng.gather(q) for q in ("x", "v", "omega")], axis=1)
    finally:
        eng.close()


def test_a_restart_mid_contact_restores_the_history(cache, monkeypatch, tmp_path):
    """write_restart mid-contact, read_restart, the same pair_style/pair_coeff and wall fix again: the slots (fix
    property/atom, written to the restart file) come back, and the run continues as a split run does."""
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    split, restarted = _restart_case(tmp_path, True), _restart_case(tmp_path, False)
    forgotten = _restart_case(tmp_path, True, forget=True)
    err = float(np.abs(restarted - split).max())
    MEASURED["restart"] = err
    assert err <= 1e-12, err
    assert np.abs(forgotten - split).max() > 1e-6  # the history matters: without it the run goes elsewhere


# --- refusals --------------------------------------------------------------------------------------------------------

GOOD = f"{_JKR} damping viscoelastic tangential linear_nohistory 0 0"


@pytest.mark.parametrize("coeff, message", [
    (f"jkr -1 0 {NU} 1 tangential linear_nohistory 0 0", "E (Young's modulus) = -1 is out of range"),
    (f"jkr {E} 0 0.6 1 tangential linear_nohistory 0 0", "nu (Poisson ratio) = 0.6"),
    (f"jkr {E} 0 {NU} 0 tangential linear_nohistory 0 0", "gamma (surface energy) = 0"),
    (f"jkr {E} nan {NU} 1 tangential linear_nohistory 0 0", "not a finite number"),
    (f"dmt {E} 0 {NU} 1 tangential linear_nohistory 0 0", "unknown normal model 'dmt'"),
    (f"jkr {E} 0 {NU} 1 damping tsuji tangential linear_nohistory 0 0", "unknown damping model 'tsuji'"),
    (f"jkr {E} 0 {NU} 1 damping viscoelastic/table 0 tangential linear_nohistory 0 0", "N (table length) = '0'"),
    (f"jkr {E} 0 {NU} 1 damping viscoelastic/table 2 1 50 3", "missing eta_2"),
    (f"jkr {E} 0 {NU} 1 damping viscoelastic/table 2 1 50 0.5 60 tangential linear_nohistory 0 0",
     "strictly increasing"),
    (f"jkr {E} 0 {NU} 1 damping viscoelastic/table 2 1 50 2 -1 tangential linear_nohistory 0 0", "eta_2"),
    (f"jkr {E} 0 {NU} 1 damping viscoelastic/table 1 0 50 tangential linear_nohistory 0 0", "v_1"),
    (f"jkr {E} 5 {NU} 1 damping viscoelastic/table 1 1 50 tangential linear_nohistory 0 0", "eta_n0 = 5 must be 0"),
    (f"jkr {E} 0 {NU} 1 damping viscoelastic", "a tangential model is required"),
    (f"jkr {E} 0 {NU} 1 tangential linear_history 1 0 0", "unknown tangential model 'linear_history'"),
    (f"jkr {E} 0 {NU} 1 tangential mindlin 0 0 0", "k_t (Mindlin tangential stiffness, or NULL) = 0"),
    (f"jkr {E} 0 {NU} 1 tangential linear_nohistory -1 0", "x_gamma_t"),
    (f"jkr {E} 0 {NU} 1 tangential linear_nohistory 0 -0.1", "mu_s"),
    (f"{GOOD} rolling sds 0 1 1", "k_roll"),
    (f"{GOOD} rolling bagi 1 1 1", "unknown rolling model 'bagi'"),
    (f"{GOOD} twisting marshall", "unknown twisting model 'marshall'"),
    (f"{GOOD} twisting sds 1 -1 1", "gamma_twist"),
    (f"{GOOD} detach sometimes", "unknown detach rule 'sometimes'"),
    (f"hertz/material {E} 0 {NU} tangential linear_nohistory 0 0 detach fixed_grip", "needs the jkr"),
    (f"{GOOD} limit_damping", "unknown keyword 'limit_damping'"),
    (f"{GOOD} rolling sds 1 1", "missing mu_roll"),
])
def test_bad_pair_coeff_words_are_refused_by_lammps(cache, monkeypatch, coeff, message):
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    with Engine(new_instance(), "bad coefficients") as eng:
        eng.command("units lj", "atom_style sphere", "region box block -2 2 -2 2 -2 4", "create_box 2 box")
        load_plugin(eng)
        eng.command("pair_style msgran")
        with pytest.raises(LammpsError, match=re.escape(message)):
            eng.command(f"pair_coeff * * {coeff}")
        with pytest.raises(LammpsError, match="must start with \\* \\* for pair style msgran"):  # one law only
            eng.command(f"pair_coeff 1 2 {GOOD}")


@pytest.mark.parametrize("tail, message", [
    ("zplane 0 5", "zhi = '5' is not supported"),
    ("xplane 0 NULL", "wall style 'xplane' is not supported"),
    ("region r", "wall style 'region' is not supported"),
    ("zplane 0 NULL wiggle z 1 1", "must end the command"),
    ("zplane zero NULL", "zlo = 'zero'"),
    ("", "no wall given"),
])
def test_bad_wall_words_are_refused_by_lammps(cache, monkeypatch, tail, message):
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    with Engine(new_instance(), "bad wall") as eng:
        eng.command("units lj", "atom_style sphere", "boundary m m m", "region box block -2 2 -2 2 -2 4",
                    "create_box 1 box")
        load_plugin(eng)
        with pytest.raises(LammpsError, match=re.escape(message)):
            eng.command(f"fix w all msgran/wall granular {GOOD} {tail}")


def _three_in_a_row(eng: Engine, style: str, comm: bool = True) -> None:
    eng.command("units lj", "atom_style sphere", "atom_modify map array", "boundary m m m",
                "region box block -2 2 -2 2 -2 4", "create_box 1 box",
                *[f"create_atoms 1 single 0 0 {z} units box" for z in (0.0, 0.999, 1.998)],
                "set type 1 diameter 1.0", f"set type 1 density {number(6.0 / math.pi)}")
    load_plugin(eng)
    eng.command(style, f"pair_coeff * * {GOOD}", *(["comm_modify vel yes"] if comm else []),
                "fix integrate all nve/sphere", "timestep 1e-4")


@pytest.mark.parametrize("style, comm, message", [
    ("pair_style msgran 1", True, "touches more than 1 spheres"),
    ("pair_style msgran", False, "comm_modify vel yes"),
    ("pair_style msgran 0", True, "slot count K = 0"),
])
def test_run_time_refusals(cache, monkeypatch, style, comm, message):
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    with Engine(new_instance(), "refusals") as eng, pytest.raises(LammpsError, match=re.escape(message)):
        _three_in_a_row(eng, style, comm)
        eng.command("run 1")


def test_three_spheres_in_a_row_run_with_enough_slots(cache, monkeypatch):
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    with Engine(new_instance(), "slots") as eng:
        _three_in_a_row(eng, "pair_style msgran 2")
        eng.command("run 10")
        assert eng.gather("f")[:, 2].sum() == pytest.approx(0.0, abs=1e-9)  # forces balance: action = reaction


# --- the Python side: words ------------------------------------------------------------------------------------------

def test_law_words_and_msgran_commands_give_the_granular_words():
    assert law_words(1e6, 0.3, 36.5) == ("jkr 1000000.0 0.0 0.3 36.5 damping viscoelastic "
                                         "tangential linear_nohistory 0.0 0.0")
    words = law_words(1e6, 0.3, 36.5, table=([0.5, 2], [10, 20.5]), tangential="mindlin", x_gamma_t=0.5, mu_s=0.3,
                      rolling=(2000, 5, 0.05), twisting=(1000, 2, 0.02), detach="fixed_grip")
    assert words == ("jkr 1000000.0 0.0 0.3 36.5 damping viscoelastic/table 2 0.5 10.0 2.0 20.5 "
                     "tangential mindlin NULL 0.5 0.3 rolling sds 2000.0 5.0 0.05 twisting sds 1000.0 2.0 0.02 "
                     "detach fixed_grip")
    assert law_words(1e6, 0.3, eta=3, tangential="mindlin", k_t=1e5) == (
        "hertz/material 1000000.0 3.0 0.3 damping viscoelastic tangential mindlin 100000.0 0.0 0.0")
    assert msgran_commands(words) == ["pair_style msgran", f"pair_coeff * * {words}", "comm_modify vel yes"]
    assert msgran_commands(words, slots=4)[0] == "pair_style msgran 4"


@pytest.mark.parametrize("kwargs, name", [
    (dict(youngs_modulus=0.0), "youngs_modulus"),
    (dict(poisson=0.6), "poisson"),
    (dict(poisson=-1.0), "poisson"),
    (dict(surface_energy=0.0), "surface_energy"),
    (dict(eta=-1.0), "eta"),
    (dict(table=([1.0, 1.0], [1.0, 2.0])), "speeds"),
    (dict(table=([2.0, 1.0], [1.0, 2.0])), "speeds"),
    (dict(table=([0.0], [1.0])), "speeds[0]"),
    (dict(table=([], [])), "speeds"),
    (dict(table=([1.0], [-1.0])), "etas[0]"),
    (dict(table=([1.0, 2.0], [1.0])), "etas"),
    (dict(table=(1.0,)), "table"),
    (dict(table=([1.0], [1.0]), eta=1.0), "eta"),
    (dict(tangential="linear_history"), "tangential"),
    (dict(k_t=1.0), "k_t"),
    (dict(tangential="mindlin", k_t=0.0), "k_t"),
    (dict(mu_s=-1.0), "mu_s"),
    (dict(rolling=(1.0, 1.0)), "rolling"),
    (dict(twisting=(0.0, 1.0, 1.0)), "twisting.k"),
    (dict(detach="never"), "detach"),
    (dict(surface_energy=None, detach="fixed_grip"), "detach"),
])
def test_law_words_refuses_bad_values(kwargs, name):
    args = dict(youngs_modulus=1e6, poisson=0.3, surface_energy=36.5) | kwargs
    with pytest.raises(ParameterError, match=rf"^{re.escape(name)}=") as err:
        law_words(**args)
    assert "must be" in str(err.value)


@pytest.mark.parametrize("words, slots, name", [("", None, "words"), (3, None, "words"), ("jkr", 0, "slots")])
def test_msgran_commands_refuses_bad_values(words, slots, name):
    with pytest.raises(ParameterError, match=rf"^{re.escape(name)}="):
        msgran_commands(words, slots)


def test_zz_report_measured_differences(capsys):
    """Not a check: prints what the comparisons above measured (pytest -s shows it)."""
    with capsys.disabled():
        for key, value in MEASURED.items():
            print(f"\n  {key}: {value}", end="")


# --- a whole throw ---------------------------------------------------------------------------------------------------

@pytest.mark.slow  # three 200-sphere throws, ~15 s
def test_a_200_sphere_throw_gives_pair_granulars_fragments():
    """The report regime's JKR + Mindlin law, 200 spheres at 1 d/tau (a break-up into 7 fragments, 106 and 86 the
    largest): the plugin with a flat table gives the fragments pair granular gives. The forces differ by summation
    order only (~1e-13): where a throw is chaotic that is enough to change fragments, so the case is one whose
    fragments survive a 1e-12 d shift of one sphere under pair granular itself (checked here too; at 3 and 10 d/tau
    such a shift already changes them, measured)."""
    from multiscale.mesoscale import generate, throw
    from multiscale.mesoscale.contact_law import bond_overlap, contact_from
    material, law = contact_from(None)
    flat = law.with_damping(DampingTable((1.0,), (law.damping_coefficient,)))
    assert flat.plugin and not law.plugin
    agg = generate(200, 2.05, 1.3, "pca", seed=2, overlap=bond_overlap(material, law))
    shifted = agg.copy()
    shifted.positions[17, 0] += 1e-12
    reference = throw(agg, material, law, 1.0)
    assert throw(shifted, material, law, 1.0).fragment_sizes == reference.fragment_sizes  # a robust case
    mine = throw(agg, material, flat, 1.0)
    assert reference.n_spheres == 200 and len(reference.fragment_sizes) > 3
    assert mine.fragment_sizes == reference.fragment_sizes and mine.outcome == reference.outcome
