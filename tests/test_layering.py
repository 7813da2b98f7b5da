"""The declared contracts between the packages: the simulator never imports the tasks, NEAT
never imports the simulator, and the simulators take their world from a WorldSpec."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from swarmtai.sim import layout
from swarmtai.sim.layout import AGGREGATION, SHARING, InputSlot, WorldSpec, world_spec
from swarmtai.tasks import TASKS, get_task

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


KERNEL_CONTRACT = (
    "swarmtai.sim.layout",
    "swarmtai.sim.params",
    "swarmtai.sim.result",
    "swarmtai.sim.states",
)
"""What the kernels may import from swarmtai besides each other: the simulator's contract."""


def test_the_kernels_import_only_each_other_and_the_sim_contract() -> None:
    imported = imported_modules(ROOT / "swarmtai" / "kernels")
    ours = {m for m in imported if m == "swarmtai" or m.startswith("swarmtai.")}
    outside = sorted(
        m for m in ours if not m.startswith("swarmtai.kernels") and m not in KERNEL_CONTRACT
    )
    assert outside == []
    assert {"swarmtai.sim.layout", "swarmtai.kernels.state"} <= ours  # the scan sees imports
    assert "swarmtai.sim" not in ours  # `from swarmtai.sim import layout` is spelled out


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


TASK_READERS = ("swarmtai/cli.py", "swarmtai/bench.py", "swarmtai/bench_behaviours.py")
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
