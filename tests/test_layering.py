"""The declared contracts between the packages: no import runs back up a floor and none closes
a circle, the world contract is the bottom floor, the simulator never imports the tasks, NEAT
never imports the simulator, the analysis reads runs only through their read-back, and the
simulators take their world from a WorldSpec."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from swarmtai.tasks import TASKS, get_task
from swarmtai.world import layout
from swarmtai.world.layout import AGGREGATION, SHARING, InputSlot, WorldSpec, world_spec

ROOT = Path(__file__).resolve().parents[1]


def imported_modules(folder: Path) -> set[str]:
    names: set[str] = set()
    for path in folder.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module:
                names.add(node.module)
            elif isinstance(node, ast.Import):
                names.update(alias.name for alias in node.names)
    return names


@pytest.mark.parametrize(
    ("folder", "banned"),
    [
        ("swarmtai/sim", ("swarmtai.tasks", "swarmtai.evaluation", "swarmtai.neat.genome")),
        ("swarmtai/kernels", ("swarmtai.tasks",)),
        ("swarmtai/neat", ("swarmtai.sim", "swarmtai.kernels", "swarmtai.tasks", "taichi")),
        ("swarmtai/analysis", ("swarmtai.sim.taichi_sim", "swarmtai.kernels", "taichi")),
    ],
)
def test_no_import_crosses_a_contract(folder: str, banned: tuple[str, ...]) -> None:
    crossing = sorted(m for m in imported_modules(ROOT / folder) if m.startswith(banned))
    assert crossing == []


def module_graph() -> dict[str, set[str]]:
    """Every module of the package -> the swarmtai modules it imports, at the top or inside a
    function alike (a lazy import is an import): ``from swarmtai.x import y`` names the
    submodule ``swarmtai.x.y`` where there is one, else ``swarmtai.x``."""
    package = ROOT / "swarmtai"
    modules = {}
    for path in sorted(package.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        edges: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("swarmtai"):
                for alias in node.names:
                    sub = f"{node.module}.{alias.name}"
                    edges.add(sub if sub in modules else str(node.module))
            elif isinstance(node, ast.Import):
                edges.update(a.name for a in node.names if a.name.startswith("swarmtai"))
        graph[name] = {e for e in edges if e in modules and e != name}
    return graph


def _faces(graph: dict[str, set[str]]) -> set[str]:
    """The package faces: an ``__init__`` that only hands on its submodules' names. Importing one
    reaches every submodule, so it is left out of the circles (its arrows are its package's)."""
    return {m for m in graph if (ROOT / m.replace(".", "/") / "__init__.py").is_file()}


def test_no_import_closes_a_circle() -> None:
    """Topological order of every module of the package (faces aside): one exists exactly when
    no import runs back up a floor."""
    graph = module_graph()
    faces = _faces(graph)
    left = {m: {e for e in edges if e not in faces} for m, edges in graph.items() if m not in faces}
    floors: list[set[str]] = []
    while left:
        ground = {m for m, edges in left.items() if not edges & set(left)}
        assert ground, f"a circle among {sorted(left)[:8]}"
        floors.append(ground)
        left = {m: e for m, e in left.items() if m not in ground}
    assert {"swarmtai.errors", "swarmtai.world.result"} <= floors[0] | floors[1]
    assert len(floors) > 5  # the scan sees the imports


def test_a_circle_would_be_found() -> None:
    graph = {"a": {"b"}, "b": {"a"}}
    left = dict(graph)
    assert not {m for m, edges in left.items() if not edges & set(left)}


FLOOR_RULES = [
    ("swarmtai.world", ("swarmtai.errors", "swarmtai.fileio", "swarmtai.typed", "swarmtai.world")),
    ("swarmtai.kernels", ("swarmtai.kernels", "swarmtai.world")),
    ("swarmtai.neat", ("swarmtai.errors", "swarmtai.fileio", "swarmtai.typed", "swarmtai.neat")),
    ("swarmtai.analysis", ("swarmtai.runs.read", "swarmtai.runs.layout", "!swarmtai.runs")),
    ("swarmtai.tasks", ("!swarmtai.sim", "!swarmtai.kernels", "!swarmtai.runs")),
    ("swarmtai.behaviours", ("!swarmtai.sim", "!swarmtai.kernels", "!swarmtai.runs")),
]
"""Per part of the package: the only swarmtai modules it may import (a prefix), or with ``!``
those it must not (the analysis: of the run directory, only the read-back and its layout)."""


@pytest.mark.parametrize(("part", "rule"), FLOOR_RULES)
def test_each_part_imports_only_the_floors_below_it(part: str, rule: tuple[str, ...]) -> None:
    graph = module_graph()
    allowed = tuple(r for r in rule if not r.startswith("!"))
    banned = tuple(r[1:] for r in rule if r.startswith("!"))
    wrong = []
    for module, edges in graph.items():
        if module != part and not module.startswith(part + "."):
            continue
        for target in sorted(edges):
            if any(target == a or target.startswith(a + ".") for a in allowed):
                continue
            if banned and not any(target == b or target.startswith(b + ".") for b in banned):
                continue
            wrong.append(f"{module} -> {target}")
    assert wrong == []


KERNEL_CONTRACT = (
    "swarmtai.world.layout",
    "swarmtai.world.params",
    "swarmtai.world.result",
    "swarmtai.world.states",
)
"""What the kernels may import from swarmtai besides each other: the world contract."""


def test_the_kernels_import_only_each_other_and_the_sim_contract() -> None:
    imported = imported_modules(ROOT / "swarmtai" / "kernels")
    ours = {m for m in imported if m == "swarmtai" or m.startswith("swarmtai.")}
    outside = sorted(
        m for m in ours if not m.startswith("swarmtai.kernels") and m not in KERNEL_CONTRACT
    )
    assert outside == []
    assert {"swarmtai.world.layout", "swarmtai.kernels.state"} <= ours  # the scan sees imports
    assert "swarmtai.sim" not in ours  # `from swarmtai.world import layout` is spelled out


def _string_constants(path: Path) -> list[tuple[int, str]]:
    """Every string literal of a module that is not a docstring, with its line."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    docstrings = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
            docstrings.add(id(node.value))
    return [
        (node.lineno, node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant)
        and isinstance(node.value, str)
        and id(node) not in docstrings
    ]


TASK_READERS = ("swarmtai/cli", "swarmtai/bench.py", "swarmtai/bench_behaviours.py")
TASK_READERS += ("swarmtai/calibration.py", "swarmtai/behaviours/state_count.py")
TASK_READERS += ("swarmtai/behaviours/average_state.py", "swarmtai/behaviours/base.py")
TASK_READERS += ("swarmtai/observers.py", "swarmtai/analysis")


@pytest.mark.parametrize("where", TASK_READERS)
def test_the_task_readers_name_no_task(where: str) -> None:
    """They read the registered tasks (names, labels, presets, report settings) from
    swarmtai.tasks.TASKS: adding a task touches its module, its registration and its tests."""
    import re

    names = re.compile(r"\b(" + "|".join(map(re.escape, TASKS)) + r")\b")
    target = ROOT / where
    paths = sorted(target.rglob("*.py")) if target.is_dir() else [target]
    literal = [
        f"{path.relative_to(ROOT)}:{line}: {text[:60]!r}"
        for path in paths
        for line, text in _string_constants(path)
        if names.search(text)
    ]
    assert literal == []


def test_the_scan_for_task_names_finds_one() -> None:
    """The scan above can fail: a module that names a task in code (not a docstring) is found."""
    import re
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "m.py"
        path.write_text('"""sharing in a docstring is fine."""\nPRESET = "sharing-fit"\n')
        found = [text for _, text in _string_constants(path) if re.search(r"\bsharing\b", text)]
    assert found == ["sharing-fit"]


def test_every_task_registers_what_the_readers_need() -> None:
    for name, task in TASKS.items():
        assert get_task(name).name == name
        assert task.label
        assert task.fit_preset.startswith(name)
        assert task.phase_preset.startswith(name)
        assert set(task.som_behaviours) <= set(get_task(name).behaviour_names)
        assert list(task.run_levels) == sorted(task.run_levels)
        if task.exploration is not None:
            assert task.exploration[0] in get_task(name).behaviour_names
        assert task.generic_baseline in get_task(name).behaviour_names


def test_the_tasks_hold_the_paper_input_layouts() -> None:
    sharing, aggregation = get_task("sharing").spec, get_task("aggregation").spec
    assert (sharing.n_inputs, sharing.n_outputs, sharing.energy, sharing.robots) == (26, 3, True, 5)
    assert (aggregation.n_inputs, aggregation.energy, aggregation.robots) == (17, False, 7)
    assert sharing.input_names()[:2] == ["obstacle_0", "obstacle_1"]
    assert sharing.input_names()[16:] == [f"station_{k}" for k in range(8)] + ["energy", "charging"]
    assert aggregation.input_names()[-1] == "count"
    assert sharing.outputs == ("left", "right", "stop")
    # the kernel's slot constants are the specs' offsets
    assert (layout.OBSTACLE, layout.ROBOT, layout.COUNT) == (0, 8, 16)
    assert (layout.STATION, layout.ENERGY, layout.CHARGING) == (16, 24, 25)
    assert get_task("sharing", 20).spec == SHARING.with_robots(20)


def test_a_world_the_kernel_does_not_compute_is_refused() -> None:
    extra = WorldSpec("sharing+", 5, (*SHARING.inputs, InputSlot("clock", 1)), energy=True)
    with pytest.raises(ValueError, match="not those of 'sharing\\+'"):
        world_spec(extra)
    assert world_spec(get_task("aggregation")) == AGGREGATION
    with pytest.raises(KeyError, match="no input slot 'station'"):
        AGGREGATION.offset("station")


def test_the_kernel_takes_its_arguments_by_the_names_of_one_table(taichi_cpu) -> None:
    """Swapping two arguments of the same type would compile and compute garbage; the kernel
    takes its control arguments by name and every array through one argument pack whose
    members are declared once, by name (swarmtai.kernels.launch.Arrays), and which the front
    end builds by keyword: a missing or unknown array is refused when the pack is built."""
    import inspect

    import numpy as np

    from swarmtai.kernels import launch

    signature = inspect.signature(launch.run_step._primal.func)
    assert tuple(signature.parameters) == launch.ARGUMENTS
    assert (*launch.CONTROL, "A") == launch.ARGUMENTS
    assert signature.parameters["A"].annotation is launch.Arrays
    assert launch.CONTROL == (
        "energy",
        "trace",
        "phase",
        "grid",
        "swarm",
        "states",
        "t0",
        "t1",
        "n_worlds",
        "n_robots",
    )
    members = tuple(launch.Arrays.members)
    assert len(members) == 35
    assert len(set(members)) == len(members)
    assert members[:4] == ("ints", "params", "rays", "init_pose")
    arrays = {name: np.zeros((1,) * launch.Arrays.members[name].ndim) for name in members}
    launch.pack_arrays(**arrays)
    with pytest.raises(TypeError, match=r"missing \['values'\], unknown \[\]"):
        launch.pack_arrays(**{name: a for name, a in arrays.items() if name != "values"})
    with pytest.raises(TypeError, match=r"missing \[\], unknown \['value'\]"):
        launch.pack_arrays(**arrays, value=arrays["values"])


def test_the_notebooks_use_only_the_public_api() -> None:
    """Every swarmtai import of the notebooks is from swarmtai.api, and each name they take is
    in its __all__; importing it starts neither Taichi nor rerun (a fresh interpreter)."""
    import json
    import re
    import subprocess
    import sys

    import swarmtai.api

    for path in sorted(Path("notebooks").glob("*.ipynb")):
        cells = json.loads(path.read_text())["cells"]
        code = "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")
        modules = re.findall(r"^\s*(?:from|import) (swarmtai[\w.]*)", code, re.M)
        assert modules, path
        assert set(modules) == {"swarmtai.api"}, (path, modules)
        tree = ast.parse(code)
        names = [
            a.name
            for n in ast.walk(tree)
            if isinstance(n, ast.ImportFrom) and (n.module or "").startswith("swarmtai")
            for a in n.names
        ]
        assert set(names) <= set(swarmtai.api.__all__), (path, names)
    probe = "import sys, swarmtai.api; print('taichi' in sys.modules, 'rerun' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert done.stdout.split() == ["False", "False"], done.stderr
    assert Path("swarmtai/py.typed").is_file()


GENERAL_WORDS = {"fitness", "random", "novelty"}
"""Strategy names that are also the names of other things (the task fitness, a benchmark case,
a timing phase): the scan below looks for the others, and for any comparison of a mode."""


def _names_a_strategy(path: Path) -> list[str]:
    from swarmtai.search.strategies import STRATEGIES

    distinctive = set(STRATEGIES) - GENERAL_WORDS
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = [f"{line}: {text!r}" for line, text in _string_constants(path) if text in distinctive]
    for node in ast.walk(tree):
        if not isinstance(node, ast.Compare):
            continue
        sides = [node.left, *node.comparators]
        mode = any(
            (isinstance(s, ast.Attribute) and s.attr == "mode")
            or (isinstance(s, ast.Name) and s.id == "mode")
            for s in sides
        )
        if mode and any(isinstance(s, (ast.Constant, ast.Tuple)) for s in sides):
            found.append(f"{node.lineno}: compares a mode with a literal")
    where = path.relative_to(ROOT) if ROOT in path.parents else path.name
    return [f"{where}:{item}" for item in found]


def test_no_module_outside_the_registry_names_a_strategy() -> None:
    """The configuration, the loop, the run files, the observers and the report go through
    swarmtai.search.strategies: adding a strategy touches its module and its registration."""
    registry = ROOT / "swarmtai" / "search" / "strategies"
    paths = [p for p in sorted((ROOT / "swarmtai").rglob("*.py")) if registry not in p.parents]
    assert [item for path in paths for item in _names_a_strategy(path)] == []


def test_the_scan_for_strategy_names_finds_one() -> None:
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "m.py"
        path.write_text(
            '"""pmcns in a docstring is fine."""\nif cfg.mode == "x":\n    M = "pmcns"\n'
        )
        found = [item.split(":", 1)[1] for item in _names_a_strategy(path)]
    assert sorted(found) == ["2: compares a mode with a literal", "3: 'pmcns'"]


def _docstring(path: Path) -> str:
    return ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""


def test_the_indexes_list_every_part() -> None:
    """The package's index names every subpackage, and each package's index every module of it
    (the run directory's, the kernels', the strategies' ...): an index that drifted from the
    tree is found here."""
    package = ROOT / "swarmtai"
    top = _docstring(package / "__init__.py")
    subpackages = sorted(p.parent.name for p in package.glob("*/__init__.py"))
    assert [s for s in subpackages if f"swarmtai.{s}`" not in top] == []
    missing = []
    for init in sorted(package.rglob("__init__.py")):
        if init.parent == package:
            continue
        dotted = ".".join(init.parent.relative_to(ROOT).parts)
        index = _docstring(init)
        parts = [p.stem for p in init.parent.glob("*.py") if not p.stem.startswith("__")]
        parts += [p.parent.name for p in init.parent.glob("*/__init__.py")]
        missing += [f"{dotted}.{m}" for m in sorted(parts) if f"{dotted}.{m}`" not in index]
    assert missing == []
