"""MAP-Elites over NEAT genomes (Mouret & Clune 2015): a grid over two components of the run's
behaviour keeps, in each cell, the fittest individual found there; every generation's parents
are drawn uniformly from the grid's elites.

- **The grid** has ``search.map_elites_bins`` cells per axis (10) over components
  ``search.map_elites_x`` and ``map_elites_y`` of the behaviour (0 and 1: b_simple's survivors
  and energy). The paper's behaviours are normalised to [0, 1]; a value lands in cell
  ``floor(v * bins)``, clipped to the grid (1.0 is the last cell, as anything beyond it).
- **Insertion**, individual by individual in the generation's order: one that lands in an empty
  cell fills it; one whose fitness is strictly higher than the cell's elite replaces it; any
  other is refused (a tie keeps the elite, so an earlier individual wins, as in pyribs'
  ``GridArchive``). The population file's ``score`` is 2 (filled), 1 (replaced) or 0 (refused).
- **Generation 0** is NEAT's initial population (fully connected, random weights). Every later
  generation is ``neat.population`` children of parents drawn uniformly from the elites, made
  with NEAT's crossover and mutation (innovation numbers kept by the population's tracker,
  :meth:`~swarmtai.neat.population.Population.breed_from`). NEAT's speciation and fitness
  sharing do not take part; the record's ``species`` is null.
- **State**: the grid (each elite's cell, fitness, coordinates, generation and genome) is the
  checkpoint's strategy entry, so a resumed run is the uninterrupted one, file for file.

The grid is this module's own rather than pyribs' ``GridArchive`` (docs/variants.md says why).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from swarmtai.errors import SwarmtaiError
from swarmtai.search.novelty import Archive
from swarmtai.search.strategies.base import Generation, SearchContext, Strategy

if TYPE_CHECKING:
    from swarmtai.neat.genome import Genome
    from swarmtai.neat.population import Population

FILLED, REPLACED, REFUSED = 2.0, 1.0, 0.0


def grid_cells(points: npt.NDArray[np.float64], bins: int) -> npt.NDArray[np.int64]:
    """(N,) the cell of each of the (N, 2) points: ``floor(v * bins)`` per axis, clipped to
    0..bins-1, numbered ``x * bins + y``."""
    index = np.clip(np.floor(np.asarray(points, np.float64) * bins), 0, bins - 1).astype(np.int64)
    return index[:, 0] * bins + index[:, 1]


@dataclass
class Elite:
    """The individual kept in one cell."""

    fitness: float
    point: tuple[float, float]
    generation: int
    genome: Genome


@dataclass(frozen=True)
class MapElitesOptions:
    """MAP-Elites' keys of ``[search]``."""

    map_elites_bins: int = 10
    """Cells per axis."""
    map_elites_x: int = 0
    """The behaviour component on the grid's first axis."""
    map_elites_y: int = 1
    """The behaviour component on its second axis."""

    def __post_init__(self) -> None:
        if not 1 <= self.map_elites_bins <= 1000:
            raise SwarmtaiError(
                f"search.map_elites_bins must be in 1..1000, got {self.map_elites_bins}"
            )
        for key in ("map_elites_x", "map_elites_y"):
            if getattr(self, key) < 0:
                raise SwarmtaiError(f"search.{key} must be >= 0, got {getattr(self, key)}")
        if self.map_elites_x == self.map_elites_y:
            raise SwarmtaiError("search.map_elites_x and map_elites_y must be two components")


class MapElites(Strategy):
    """A grid of elites, parents drawn from it (module docstring)."""

    name = "map-elites"
    label = "ME"
    source = "Mouret & Clune 2015 (MAP-Elites)"
    Options = MapElitesOptions
    uses_behaviour = True

    def __init__(self, context: SearchContext, options: MapElitesOptions) -> None:
        super().__init__(context, options)
        self.cells: dict[int, Elite] = {}
        self.inserted = 0

    @classmethod
    def check(cls, options: Any, dimension: int | None) -> None:
        if dimension is None:
            raise SwarmtaiError("search.mode = map-elites needs a vector behaviour, not counts")
        for key in ("map_elites_x", "map_elites_y"):
            if getattr(options, key) >= dimension:
                raise SwarmtaiError(
                    f"search.{key} = {getattr(options, key)} is not a component of the run's "
                    f"behaviour here (it has {dimension}: 0..{dimension - 1}); name two that "
                    "exist with search.map_elites_x and search.map_elites_y"
                )

    def points(self, behaviours: Any) -> npt.NDArray[np.float64]:
        """(P, 2) the grid coordinates of the behaviours."""
        o = self.options
        values = np.asarray(behaviours, np.float64)
        return values[:, [o.map_elites_x, o.map_elites_y]]

    def score(self, generation: Generation, rng: np.random.Generator) -> npt.NDArray[np.float64]:
        """Insert the generation, individual by individual; each one's outcome is its score
        (2 filled, 1 replaced, 0 refused)."""
        points = self.points(generation.behaviours)
        cells = grid_cells(points, self.options.map_elites_bins)
        fitness = np.asarray(generation.fitness, np.float64)
        outcome = np.full(fitness.shape[0], REFUSED)
        for i, cell in enumerate(cells.tolist()):
            elite = self.cells.get(cell)
            if elite is not None and not fitness[i] > elite.fitness:
                continue
            outcome[i] = FILLED if elite is None else REPLACED
            self.cells[cell] = Elite(
                float(fitness[i]),
                (float(points[i, 0]), float(points[i, 1])),
                generation.number,
                generation.genomes[i],
            )
        self.inserted = int(np.count_nonzero(outcome))
        return outcome

    def ask(self, population: Population) -> list[Genome]:
        return population.ask()

    def tell(self, population: Population, scores: npt.NDArray[np.float64]) -> int | None:
        """The next generation: children of elites drawn uniformly (no species)."""
        elites = [self.cells[c] for c in sorted(self.cells)]
        population.breed_from([e.genome for e in elites], [e.fitness for e in elites])
        return None

    @property
    def archive(self) -> Archive | None:
        return None

    def record(self) -> dict[str, Any]:
        """Cells filled, and how many of the generation entered the grid."""
        return {**super().record(), "cells": len(self.cells), "inserted": self.inserted}

    def state(self) -> dict[str, Any]:
        """The grid: ``[cell, fitness, x, y, generation, genome]`` per elite, by cell."""
        from swarmtai.neat.genome_json import genome_to_dict

        return {
            "cells": [
                [c, e.fitness, e.point[0], e.point[1], e.generation, genome_to_dict(e.genome)]
                for c, e in sorted(self.cells.items())
            ]
        }

    def restore(self, state: Mapping[str, Any], archive: Archive | None) -> None:
        from swarmtai.neat.genome_json import genome_from_dict

        self.cells = {
            int(c): Elite(float(f), (float(x), float(y)), int(g), genome_from_dict(genome))
            for c, f, x, y, g, genome in state["cells"]
        }

    @classmethod
    def check_state(cls, state: Mapping[str, Any], options: Any) -> str | None:
        from swarmtai.errors import GenomeError
        from swarmtai.neat.genome_json import genome_from_dict

        cells = state.get("cells")
        if not isinstance(cells, list) or not cells:
            return "its MAP-Elites grid holds no elites"
        total = options.map_elites_bins**2
        seen = set()
        for row in cells:
            if not isinstance(row, list) or len(row) != 6:
                return "a MAP-Elites elite is not [cell, fitness, x, y, generation, genome]"
            cell, fitness, x, y, generation, genome = row
            numbers = (fitness, x, y)
            if (
                isinstance(cell, bool)
                or not isinstance(cell, int)
                or not 0 <= cell < total
                or cell in seen
                or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in numbers)
                or not all(np.isfinite(v) for v in numbers)
                or not 0.0 <= fitness <= 1.0
                or not isinstance(generation, int)
                or generation < 0
            ):
                return f"bad MAP-Elites elite in cell {cell!r}"
            seen.add(cell)
            try:
                genome_from_dict(genome)
            except (GenomeError, KeyError, TypeError, ValueError) as exc:
                return f"the MAP-Elites elite in cell {cell} has a bad genome ({exc})"
        return None
