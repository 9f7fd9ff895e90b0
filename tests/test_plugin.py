"""The msgran pair-style plugin (multiscale.plugin): its cached build, its loading, that a one-entry eta table
reproduces ``pair granular jkr ... damping viscoelastic`` to round-off, that each contact takes the eta of its own
closing speed, and that bad coefficients are refused. Small real LAMMPS runs, DEM reduced units."""
import math
import re

import numpy as np
import pytest

import multiscale.plugin as plugin
from multiscale.errors import LammpsError, ParameterError
from multiscale.lammps import Engine, engine_info, new_instance, number
from multiscale.laws import ContactModel, DampingTable
from multiscale.mesoscale.material import REPORT_REGIME
from multiscale.plugin import PluginError, build_plugin, load_plugin, msgran_commands, plugin_cache_dir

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
        assert not eng.has_style("pair", "msgran")
        load_plugin(eng)
        assert eng.has_style("pair", "msgran")
        load_plugin(eng)  # a second load into the same instance is harmless
        assert eng.has_style("pair", "msgran")
    text = log.read_text()
    assert "Loading plugin: msgran" in text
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
    law = msgran_commands(E, NU, GAMMA, [1.0], [50.0])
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


# --- physics ---------------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("speed, outcome, offset", [(0.5, "sticks", 0.0), (1.5, "detaches", 0.0),
                                                   (5.0, "detaches", 0.0), (5.0, "detaches", 0.3)])
def test_a_one_entry_table_is_pair_granular_jkr_viscoelastic(cache, monkeypatch, speed, outcome, offset):
    """Every step's z and vz of both spheres agree to 1e-10 of their largest magnitude, the contact starts and
    ends at the same step, and a detaching contact ends in tension (JKR pull-off). The oblique case (offset 0.3 d)
    checks the normal the damping is projected on (a half-step normal differs by 4e-7 there)."""
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    eta, steps = 50.0, 3000
    ref = _impacts(_granular(eta), [speed], steps, False, offset)[:, 0]
    ours = _impacts(msgran_commands(E, NU, GAMMA, [1.0], [eta]), [speed], steps, True, offset)[:, 0]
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
    ours = _impacts(msgran_commands(E, NU, GAMMA, table.speeds, table.coefficients), speeds, steps, True)
    for k, u in enumerate(speeds):
        eta = table.at(u)
        ref = _impacts(_granular(eta), [u], steps, False)[:, 0]
        final_ours, final_ref = ours[-1, k, 2] - ours[-1, k, 3], ref[-1, 2] - ref[-1, 3]
        assert abs(final_ours - final_ref) <= RTOL * u, (u, eta, final_ours, final_ref)
        assert np.array_equal(_contact_steps(ours[:, k]), _contact_steps(ref))
        other = _impacts(_granular(table.coefficients[0] if k else table.coefficients[-1]), [u], steps, False)[:, 0]
        assert abs((other[-1, 2] - other[-1, 3]) - final_ref) > 1e-6 * u  # the test can tell the etas apart
    assert table.at(1.0) not in table.coefficients  # the middle pair's eta is an interpolated one


# --- refusals --------------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("coeff, message", [
    ("-1 0.3 1 1 1 50", "Young's modulus E = -1"),
    ("1e6 0.5 1 1 1 50", "Poisson ratio nu = 0.5"),
    ("1e6 0.3 0 1 1 50", "surface energy gamma = 0"),
    ("1e6 0.3 1 0 1 50", "table length N = 0"),
    ("1e6 0.3 1 2 1 50 3", "N = 2 entries needs 4 numbers"),
    ("1e6 0.3 1 2 1 50 0.5 60", "strictly increasing"),
    ("1e6 0.3 1 2 1 50 2 -1", "eta_2 = -1"),
    ("1e6 0.3 1 1 0 50", "speed v_1 = 0"),
    ("1e6 0.3 1", "needs E nu gamma N"),
])
def test_bad_pair_coeff_values_are_refused_by_lammps(cache, monkeypatch, coeff, message):
    monkeypatch.setenv("MULTISCALE_PLUGIN_CACHE", str(cache))
    with Engine(new_instance(), "bad coefficients") as eng:
        eng.command("units lj", "atom_style sphere", "region box block -2 2 -2 2 -2 4", "create_box 1 box")
        load_plugin(eng)
        eng.command("pair_style msgran")
        with pytest.raises(LammpsError, match=re.escape(message)):
            eng.command(f"pair_coeff * * {coeff}")


def _three_in_a_row(eng: Engine, style: str, comm: bool = True) -> None:
    eng.command("units lj", "atom_style sphere", "atom_modify map array", "boundary m m m",
                "region box block -2 2 -2 2 -2 4", "create_box 1 box",
                *[f"create_atoms 1 single 0 0 {z} units box" for z in (0.0, 0.999, 1.998)],
                "set type 1 diameter 1.0", f"set type 1 density {number(6.0 / math.pi)}")
    load_plugin(eng)
    eng.command(style, f"pair_coeff * * {number(E)} {number(NU)} {number(GAMMA)} 1 1.0 50.0",
                *(["comm_modify vel yes"] if comm else []), "fix integrate all nve/sphere", "timestep 1e-4")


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


def test_msgran_commands_gives_the_lammps_words():
    assert msgran_commands(1e6, 0.3, 36.5, [0.5, 2], [10, 20.5]) == [
        "pair_style msgran", "pair_coeff * * 1000000.0 0.3 36.5 2 0.5 10.0 2.0 20.5", "comm_modify vel yes"]
    out = msgran_commands(1e6, 0.3, 36.5, [0.5, 2], [10, 20.5], slots=4)
    assert out == ["pair_style msgran 4", "pair_coeff * * 1000000.0 0.3 36.5 2 0.5 10.0 2.0 20.5",
                   "comm_modify vel yes"]


@pytest.mark.parametrize("kwargs, name", [
    (dict(youngs_modulus=0.0), "youngs_modulus"),
    (dict(poisson=0.5), "poisson"),
    (dict(poisson=-1.0), "poisson"),
    (dict(surface_energy=0.0), "surface_energy"),
    (dict(speeds=[1.0, 1.0], etas=[1.0, 2.0]), "speeds"),
    (dict(speeds=[2.0, 1.0], etas=[1.0, 2.0]), "speeds"),
    (dict(speeds=[0.0], etas=[1.0]), "speeds[0]"),
    (dict(speeds=[], etas=[]), "speeds"),
    (dict(speeds=[1.0], etas=[-1.0]), "etas[0]"),
    (dict(speeds=[1.0, 2.0], etas=[1.0]), "etas"),
    (dict(speeds=1.0), "speeds"),
    (dict(slots=0), "slots"),
])
def test_msgran_commands_refuses_bad_values(kwargs, name):
    args = dict(youngs_modulus=1e6, poisson=0.3, surface_energy=36.5, speeds=[1.0], etas=[50.0]) | kwargs
    with pytest.raises(ParameterError, match=rf"^{re.escape(name)}=") as err:
        msgran_commands(**args)
    assert "must be" in str(err.value)
