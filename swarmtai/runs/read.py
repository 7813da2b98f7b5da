"""A run directory read back for analysis and notebooks (:func:`load_run`, :class:`Run`):
its configuration, records, archive, populations and best genomes, loose or packed. Nothing
here writes; the analysis imports only this of the run directory."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.errors import SwarmtaiError
from swarmtai.neat.genome import Genome
from swarmtai.neat.genome_json import genome_from_dict, load_genome
from swarmtai.runs.layout import (
    ARCHIVE,
    CONFIG,
    GENERATIONS,
    best_path,
    population_path,
    read_npz,
)
from swarmtai.runs.packed import (
    is_packed,
    read_packed_best,
    read_packed_population,
)


def read_records(run_dir: Path) -> list[dict[str, Any]]:
    """Every complete line of generations.jsonl (a torn last line is ignored)."""
    path = run_dir / GENERATIONS
    if not path.exists():
        return []
    records = []
    for line in _record_lines(path):
        if not isinstance(line, dict):
            break
        records.append(line)
    return records


def _record_lines(path: Path) -> list[Any]:
    """Every line of generations.jsonl parsed (None where a line is not JSON)."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SwarmtaiError(f"cannot read {path}: {type(exc).__name__}") from exc
    out: list[Any] = []
    for line in text.splitlines():
        try:
            out.append(json.loads(line))
        except (ValueError, RecursionError):
            out.append(None)
    return out


_MISSING = object()
"""A record's field that is not there (``None`` is a field that is there, as NaN)."""


@dataclass
class Run:
    """A run directory read back for analysis (:func:`load_run`)."""

    path: Path
    config: dict[str, Any]
    records: list[dict[str, Any]]
    """One dict per finished generation (generations.jsonl)."""
    archive: dict[str, npt.NDArray[Any]]
    """``behaviours`` (A, D) and ``generation`` (A,); empty arrays without novelty."""
    _fitness_complexity: list[tuple[npt.NDArray[Any], npt.NDArray[Any]]] | None = field(
        default=None, repr=False, compare=False
    )
    _packed: list[dict[str, npt.NDArray[Any]]] | None = field(
        default=None, repr=False, compare=False
    )
    """A packed run's population arrays, read once (:mod:`swarmtai.runs.packed`)."""
    _packed_best: list[Any] | None = field(default=None, repr=False, compare=False)
    """A packed run's best genomes (JSON objects), decompressed once."""

    @property
    def packed(self) -> bool:
        """Whether the run is stored packed (docs/evolution.md, "Packed runs")."""
        return is_packed(self.path)

    def __repr__(self) -> str:
        """One line: the folder, preset, seed and generations (the records are in ``records``)."""
        run = self.config.get("run", {})
        total = run.get("generations", "?")
        state = "finished" if self.finished else f"of {total}"
        return (
            f"Run({str(self.path)!r}, {self.config.get('preset') or run.get('task', '?')} seed "
            f"{run.get('seed', '?')}, {self.generations} generations {state}"
            f"{', packed' if self.packed else ''})"
        )

    def _repr_html_(self) -> str:
        """A notebook shows the run as a small table: what it is and where it stands."""
        import html

        run, search = self.config.get("run", {}), self.config.get("search", {})
        last = self.records[-1] if self.records else {}
        rows = {
            "folder": str(self.path),
            "preset": self.config.get("preset") or run.get("task", "?"),
            "search": f"{search.get('mode', '?')} on b_{search.get('behaviour', '?')}",
            "seed": run.get("seed", "?"),
            "generations": f"{self.generations} of {run.get('generations', '?')}",
            "best so far": f"{last['best_so_far']:.4f}" if "best_so_far" in last else "-",
            "archive": last.get("archive_size", "-"),
            "layout": "packed" if self.packed else "loose",
        }
        cells = "".join(
            f"<tr><th>{k}</th><td>{html.escape(str(v))}</td></tr>" for k, v in rows.items()
        )
        return f"<table>{cells}</table>"

    @property
    def generations(self) -> int:
        return len(self.records)

    @property
    def finished(self) -> bool:
        """Whether the run reached its configured ``run.generations``."""
        return self.generations >= int(self.config["run"]["generations"])

    def column(self, name: str) -> npt.NDArray[np.float64]:
        """One field of every generation record as an array (None -> NaN); a record without it,
        or with something other than a number, is an error naming the file."""
        values = []
        for r in self.records:
            value = r.get(name, _MISSING)
            if value is None:
                value = np.nan
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise SwarmtaiError(
                    f"{self.path / GENERATIONS}: generation {r.get('generation', '?')} has no "
                    f"number {name!r}"
                )
            values.append(value)
        return np.array(values, float)

    def table(self) -> dict[str, npt.NDArray[Any]]:
        """The per-generation table: field name -> array (timings as ``seconds_<phase>``)."""
        if not self.records:
            return {}
        out = {k: self.column(k) for k, v in self.records[0].items() if k != "seconds"}
        for phase in self.records[0].get("seconds", {}):
            out[f"seconds_{phase}"] = np.array([r["seconds"][phase] for r in self.records])
        return out

    def population(self, generation: int) -> dict[str, npt.NDArray[Any]]:
        """fitness, score, complexity and behaviour_<name> of one generation's individuals."""
        if not self.packed:
            return read_npz(population_path(self.path, generation))
        if self._packed is None:
            self._packed = read_packed_population(self.path)
        if not 0 <= generation < len(self._packed):
            raise SwarmtaiError(f"{self.path} holds no population of generation {generation}")
        return dict(self._packed[generation])

    def fitness_complexity(self) -> list[tuple[npt.NDArray[Any], npt.NDArray[Any]]]:
        """Every generation's (fitness, complexity) arrays, read once and kept: the complexity
        tables and their tests look at them level after level."""
        if self._fitness_complexity is None:
            pops = [self.population(g) for g in range(self.generations)]
            self._fitness_complexity = [(p["fitness"], p["complexity"]) for p in pops]
        return self._fitness_complexity

    def behaviours(self, name: str) -> npt.NDArray[np.float64]:
        """(generations, P, D) behaviour ``name`` of every individual of every generation (a
        vector behaviour; :meth:`behaviour_values` reads sparse counts too)."""
        pops = [self.population(g) for g in range(self.generations)]
        if pops and f"behaviour_{name}" not in pops[0]:
            raise SwarmtaiError(
                f"{self.path}: no vector behaviour {name!r} stored (sparse counts: "
                "use behaviour_values)"
            )
        return np.stack([p[f"behaviour_{name}"] for p in pops])

    def archive_behaviours(self) -> Any:
        """The novelty archive's behaviours: (A, D) vectors or
        :class:`~swarmtai.behaviours.values.SparseCounts` (empty without novelty)."""
        from swarmtai.behaviours.values import from_arrays

        values = from_arrays(self.archive, "behaviours")
        return np.zeros((0, 0)) if values is None else values

    def behaviour_values(self, name: str, generation: int) -> Any:
        """Behaviour ``name`` of one generation's individuals: (P, D) vectors or
        :class:`~swarmtai.behaviours.values.SparseCounts` (None: not stored)."""
        from swarmtai.behaviours.values import from_arrays

        return from_arrays(self.population(generation), f"behaviour_{name}")

    def best_genome(self, generation: int | None = None) -> Genome:
        """The highest-fitness genome of ``generation`` (default: the last one)."""
        g = self.generations - 1 if generation is None else generation
        if not 0 <= g < self.generations:
            raise SwarmtaiError(f"{self.path} has generations 0..{self.generations - 1}, not {g}")
        if not self.packed:
            return load_genome(best_path(self.path, g))
        if self._packed_best is None:
            self._packed_best = read_packed_best(self.path)
        genomes = self._packed_best
        if g >= len(genomes):
            raise SwarmtaiError(f"{self.path}: its packed best genomes stop before generation {g}")
        return genome_from_dict(genomes[g])


def read_config_file(run_dir: Path) -> dict[str, Any]:
    """The resolved configuration stored in config.toml."""
    from swarmtai.fileio import tomllib

    path = run_dir / CONFIG
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise SwarmtaiError(f"{run_dir} is not a run directory (no readable {CONFIG})") from exc
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, RecursionError) as exc:
        raise SwarmtaiError(f"corrupt {path}: {exc}") from exc
    run = data.get("run")
    if not isinstance(run, dict) or not isinstance(run.get("task"), str):
        raise SwarmtaiError(f"{path} is not a swarmtai run's configuration (no [run] task)")
    return data


def load_run(path: str | Path) -> Run:
    """Read a run directory for notebooks: config, per-generation records, archive, genomes."""
    run_dir = Path(path)
    config = read_config_file(run_dir)
    archive_file = run_dir / ARCHIVE
    if archive_file.exists():
        archive = read_npz(archive_file)
    else:
        archive = {"behaviours": np.zeros((0, 0)), "generation": np.zeros(0, np.int64)}
    records = read_records(run_dir)
    if (run_dir / GENERATIONS).exists():
        lines = _record_lines(run_dir / GENERATIONS)
        for i, line in enumerate(lines[len(records) :], start=len(records)):
            if line is None and i == len(lines) - 1:
                break  # a torn last line: the run was stopped while writing it
            raise SwarmtaiError(
                f"{run_dir / GENERATIONS}: line {i + 1} is not a JSON object; the run's history "
                "is damaged (a run is never analysed with some of its generations dropped)"
            )
    numbers = [r.get("generation") for r in records]
    if numbers != list(range(len(records))):
        first = next((i for i, g in enumerate(numbers) if g != i), 0)
        raise SwarmtaiError(
            f"{run_dir / GENERATIONS}: record {first + 1} is generation {numbers[first]!r}, "
            f"not {first}; the records must count the generations from 0"
        )
    return Run(run_dir, config, records, archive)
