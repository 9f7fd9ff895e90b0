"""House rules that the linters do not check: function length, ``__all__``, no private names across modules, no
imports hidden in functions, a docstring on every public callable, the user's matplotlib backend left alone, and
the scene files shipped inside the package."""
import ast
import importlib
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "multiscale"
MODULES = sorted(p for p in PACKAGE.rglob("*.py") if p.name != "__main__.py")
#: Imports allowed inside a function: the optional dask.distributed; lammps, which must come after the MPICH
#: library has been preloaded (multiscale.lammps.load); matplotlib, 0.5 s to import, only where a figure is drawn
#: (worker processes, which import the stage modules, never draw); multiscale.cli from the console command (spawned
#: workers re-import the command's script).
#: Imports allowed inside a function: optional (dask), heavy for what uses them (matplotlib), or kept out of an MPI
#: rank's start-up (ase.build, ase.io: ~0.65 s of each rank's, issue 29).
LAZY_ALLOWED = {"dask.distributed", "lammps", "matplotlib.collections", "matplotlib.figure", "matplotlib.ticker",
                "multiscale.cli", "ase.build", "ase.io"}
MAX_FUNCTION_LINES = 80


def _tree(path: Path) -> ast.Module:
    return ast.parse(path.read_text(), filename=str(path))


def _functions(tree):
    return [n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))]


def test_the_rules_see_the_whole_package():
    assert len(MODULES) > 40 and PACKAGE / "runner.py" in MODULES


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_function_over_80_lines(path):
    long = [(f.name, f.end_lineno - f.lineno + 1) for f in _functions(_tree(path))
            if f.end_lineno - f.lineno + 1 > MAX_FUNCTION_LINES]  # signature to end, docstring included
    assert not long, f"functions over {MAX_FUNCTION_LINES} lines: {long}"


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_every_module_declares_all_and_it_names_real_things(path):
    tree = _tree(path)
    declared = [n for n in tree.body if isinstance(n, ast.Assign) and any(
        isinstance(t, ast.Name) and t.id == "__all__" for t in n.targets)]
    if path == PACKAGE / "__init__.py":
        return  # the root holds only __version__
    assert declared, "no __all__"
    names = ast.literal_eval(declared[0].value)
    defined = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            defined.add(node.name)
        elif isinstance(node, ast.Assign):
            defined |= {t.id for t in node.targets if isinstance(t, ast.Name)}
            defined |= {e.id for t in node.targets if isinstance(t, ast.Tuple) for e in t.elts}
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            defined.add(node.target.id)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            defined |= {(a.asname or a.name).split(".")[0] for a in node.names}
        if isinstance(node, ast.Assign) and [t.id for t in node.targets if isinstance(t, ast.Name)] == ["_LAZY"]:
            defined |= set(ast.literal_eval(node.value))  # PEP 562: names its __getattr__ imports on first use
    missing = [n for n in names if n not in defined]
    assert not missing, f"__all__ names what the module does not define: {missing}"
    assert not [n for n in names if n.startswith("_")]


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_module_docstrings_are_short(path):
    """A module says what it holds in at most 15 lines; narratives belong in docs/."""
    doc = ast.get_docstring(_tree(path), clean=False)
    assert path.name == "__main__.py" or (doc and len(doc.splitlines()) <= 15)


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_only_the_engine_module_reaches_into_lammps(path):
    """Outside multiscale/lammps.py no code calls a LAMMPS instance (``x.lmp.method``): it goes through Engine
    (an ASE calculator's instance is wrapped, ``Engine(calc.lmp)``, or handed to it, ``calc.lmp = ...``)."""
    if path == PACKAGE / "lammps.py":
        return
    reach = [n.lineno for n in ast.walk(_tree(path))
             if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Attribute) and n.value.attr == "lmp"]
    assert not reach, f"lines {reach} call the LAMMPS instance directly"


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_private_names_imported_across_modules(path):
    bad = [(n.module, a.name) for n in ast.walk(_tree(path)) if isinstance(n, ast.ImportFrom)
           for a in n.names if a.name.startswith("_") and a.name != "__version__"]
    assert not bad


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_import_hidden_in_a_function(path):
    hidden = []
    for f in _functions(_tree(path)):
        for n in ast.walk(f):
            if isinstance(n, ast.Import):
                hidden += [a.name for a in n.names if a.name not in LAZY_ALLOWED]
            elif isinstance(n, ast.ImportFrom) and (n.level or n.module not in LAZY_ALLOWED):
                hidden.append("." * n.level + (n.module or ""))
    assert not hidden, f"imports inside functions: {hidden}"


def test_no_module_imports_pyplot_or_sets_a_backend():
    for path in MODULES:
        tree = _tree(path)
        imports = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
        imports += [f"{n.module}.{a.name}" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) for a in n.names]
        assert not [m for m in imports if "pyplot" in m], path
        assert "matplotlib.use(" not in path.read_text() and "rcParams" not in path.read_text(), path


def test_importing_every_module_and_drawing_keeps_the_users_backend():
    """The user picked the svg backend before importing anything: every module of the package imported and a
    figure drawn and saved, the backend is still theirs and pyplot never loaded."""
    code = ("import importlib, pkgutil, sys, tempfile, matplotlib; matplotlib.use('svg'); import multiscale; "
            "[importlib.import_module(m.name) for m in pkgutil.walk_packages(multiscale.__path__, 'multiscale.') "
            "if not m.name.endswith('__main__')]; from multiscale.plots import plot_alpha; "
            "plot_alpha([dict(velocity=1.0, alpha=dict(value=2.0, ci=[1.8, 2.3]))], tempfile.mktemp('.png')); "
            "print(matplotlib.get_backend(), 'matplotlib.pyplot' in sys.modules, len(sys.modules) > 100)")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert res.stdout.split() == ["svg", "False", "True"]


def _public_callables(path: Path):
    """(qualified name, node) of every public callable of a module: the functions and classes that ``__all__``
    names or whose names are not private, and the public methods (properties included) of those classes."""
    tree = _tree(path)
    named = set()
    for n in tree.body:
        if isinstance(n, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__all__" for t in n.targets):
            named = set(ast.literal_eval(n.value))
    for n in tree.body:
        if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and (
                n.name in named or not n.name.startswith("_")):
            yield n.name, n
            if isinstance(n, ast.ClassDef):
                yield from ((f"{n.name}.{m.name}", m) for m in n.body
                            if isinstance(m, (ast.FunctionDef, ast.AsyncFunctionDef)) and not m.name.startswith("_"))


def test_the_docstring_rule_sees_functions_classes_and_methods():
    seen = dict(_public_callables(PACKAGE / "mesoscale" / "impact.py"))
    assert {"throw", "ImpactResult", "ImpactResult.to_dict"} <= set(seen) and "_run" not in seen


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_every_public_callable_has_a_docstring(path):
    missing = [name for name, node in _public_callables(path) if not (ast.get_docstring(node) or "").strip()]
    assert not missing, f"public callables without a docstring: {missing}"


@pytest.mark.slow  # pip builds and installs a wheel, ~7 s: CI's second step
def test_a_built_wheel_ships_the_scenes_and_finds_the_default_from_anywhere(tmp_path):
    """``pip install .`` (not editable) gets the scenes: build the wheel, unpack it elsewhere and load the default
    scene from another directory with only the unpacked package on the path."""
    root = PACKAGE.parent
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path / "dist"),
                            str(root)], capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    wheel = next((tmp_path / "dist").glob("multiscale-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    assert {"multiscale/scenes/default.toml", "multiscale/scenes/report_full.toml"} <= set(names)
    zipfile.ZipFile(wheel).extractall(tmp_path / "site")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import multiscale.scene as s; "
            "assert s.__file__.startswith(sys.argv[1]), s.__file__; sc = s.load_scene(); "
            "print(sc.mesoscale.spheres, s.load_scene('report_full').mesoscale.spheres)")
    res = subprocess.run([sys.executable, "-c", code, str(tmp_path / "site")], cwd=elsewhere, capture_output=True,
                         text=True)
    assert res.returncode == 0, res.stderr
    assert res.stdout.split() == ["200", "4096"]


def test_the_console_command_and_the_stage_modules_stay_light():
    """Spawned workers re-import the console script and import the stage modules: neither may pull in every
    verb or matplotlib (about 1 s a process)."""
    code = ("import sys, multiscale.console, multiscale.atomistic.sweep, multiscale.mesoscale.campaign; "
            "print(sorted(m for m in ('multiscale.cli', 'multiscale.pipeline', 'matplotlib') if m in sys.modules))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert res.stdout.strip() == "[]"


def test_a_lazy_package_gives_every_name_it_promises():
    """multiscale.atomistic imports its names on first use (PEP 562): each name of its ``__all__`` resolves to the
    object of the submodule ``_LAZY`` names, and an unknown name is an AttributeError."""
    import multiscale.atomistic as atomistic
    for name in atomistic.__all__:
        module = importlib.import_module(f"multiscale.atomistic.{atomistic._LAZY[name]}")
        assert getattr(atomistic, name) is getattr(module, name)
    assert set(atomistic.__all__) == set(atomistic._LAZY) and "run_sweep" in dir(atomistic)
    with pytest.raises(AttributeError, match="no_such_name"):
        _ = atomistic.no_such_name
