"""The NEAT population behind an ask/tell interface.

``population.ask()`` returns the genomes to score; ``population.tell(scores)`` speciates them,
updates the species, and breeds the next generation. Scores are whatever the caller selects on
(fitness, novelty, ...): any finite real numbers, all equal included. The whole state (genomes,
species, innovation counters, threshold and the generator's state) round-trips through JSON, so
a restored population breeds bit-identical offspring.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.errors import SwarmtaiError
from swarmtai.neat.config import NeatConfig
from swarmtai.neat.genome import Genome, fully_connected
from swarmtai.neat.genome_json import genome_from_dict, genome_to_dict
from swarmtai.neat.innovation import InnovationTracker
from swarmtai.neat.reproduction import (
    age_factor,
    allocate_offspring,
    breed_species,
    offspring_of,
    shared_scores,
    shifted_scores,
)
from swarmtai.neat.species import Species, adjust_threshold, speciate

FORMAT = "swarmtai-neat/1"


@dataclass(frozen=True)
class GenerationReport:
    """What :meth:`Population.tell` learned about the generation it was told."""

    generation: int
    best_index: int
    best_score: float
    mean_score: float
    best_genome: Genome
    species: int
    """Species of the told generation (after speciation, before stagnation removal)."""
    species_sizes: tuple[int, ...]
    threshold: float
    """Compatibility threshold for the next speciation."""


class Population:
    """A NEAT population (paper §3.2, with NEAT4J's generation loop)."""

    def __init__(
        self,
        n_inputs: int,
        n_outputs: int,
        config: NeatConfig,
        rng: np.random.Generator,
        *,
        initial: Sequence[Genome] | None = None,
    ) -> None:
        self.config = config
        self.rng = rng
        self.n_inputs, self.n_outputs = n_inputs, n_outputs
        self.generation = 0
        if initial is None:
            initial = [
                fully_connected(n_inputs, n_outputs, rng, config) for _ in range(config.population)
            ]
        self.genomes: list[Genome] = list(initial)
        top_node = max(n.id for g in self.genomes for n in g.nodes)
        top_innovation = max(
            (c.innovation for g in self.genomes for c in g.connections), default=-1
        )
        self.tracker = InnovationTracker(top_innovation + 1, top_node + 1)
        self.species: list[Species] = []
        self.next_species_id = 0
        self.threshold = config.threshold

    def ask(self) -> list[Genome]:
        """The genomes of the current generation, to be scored in this order."""
        return list(self.genomes)

    def tell(self, scores: Sequence[float] | npt.NDArray[np.float64]) -> GenerationReport:
        """Score the current generation and replace it by the next one."""
        cfg = self.config
        values = np.asarray(scores, np.float64)
        if values.shape != (len(self.genomes),):
            raise SwarmtaiError(
                f"tell() needs {len(self.genomes)} scores, got shape {values.shape}"
            )
        if not np.all(np.isfinite(values)):
            bad = int(np.nonzero(~np.isfinite(values))[0][0])
            raise SwarmtaiError(f"score of genome {bad} is not finite ({values[bad]})")
        gen = self.generation
        species, self.next_species_id = speciate(
            self.genomes, self.species, self.threshold, self.next_species_id, gen, cfg
        )
        best_index = int(np.argmax(values))
        ages = np.ones(len(values))
        for s in species:
            ages[s.members] = age_factor(gen - s.created, cfg)
        adjusted = shifted_scores(values, cfg) * ages
        for s in species:
            top = float(values[s.members].max())
            average = float(adjusted[s.members].mean())
            if top > s.best_score:
                s.best_score, s.last_improved = top, gen
            if cfg.stagnation_rule == "neat4j" and average > s.best_average:
                s.best_average, s.last_improved = average, gen
        sizes = tuple(len(s.members) for s in species)
        survivors = [
            s for s in species if gen - s.last_improved < cfg.stagnation or best_index in s.members
        ]
        self.threshold = adjust_threshold(self.threshold, len(species), cfg)
        counts = allocate_offspring(
            shared_scores(adjusted, survivors), [len(s.members) for s in survivors], cfg.population
        )
        champion = next(i for i, s in enumerate(survivors) if best_index in s.members)
        if counts[champion] == 0:  # the best individual's species always breeds
            counts[int(np.argmax(counts))] -= 1
            counts[champion] = 1
        self.tracker.new_generation()
        children: list[Genome] = []
        for s, n in zip(survivors, counts, strict=True):
            children += breed_species(
                s.members, n, self.genomes, values, self.rng, cfg, self.tracker
            )
            best_member = max(s.members, key=lambda i: (values[i], -i))
            s.representative = self.genomes[best_member]
        report = GenerationReport(
            generation=gen,
            best_index=best_index,
            best_score=float(values[best_index]),
            mean_score=float(values.mean()),
            best_genome=self.genomes[best_index],
            species=len(species),
            species_sizes=sizes,
            threshold=self.threshold,
        )
        self.species = [s for s, n in zip(survivors, counts, strict=True) if n > 0]
        self.genomes = children
        self.generation = gen + 1
        return report

    def breed_from(self, parents: Sequence[Genome], fitness: Sequence[float]) -> None:
        """Replace the generation by ``population`` children of ``parents`` (drawn uniformly,
        :func:`~swarmtai.neat.reproduction.offspring_of`), with the population's generator and
        innovation numbers: the next generation of a search that selects its own parents
        (MAP-Elites). Species are not formed."""
        self.tracker.new_generation()
        self.genomes = offspring_of(
            parents, fitness, self.config.population, self.rng, self.config, self.tracker
        )
        self.generation += 1

    # ---- serialisation -------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """The whole state as JSON-ready data."""
        return {
            "format": FORMAT,
            "config": self.config.to_dict(),
            "inputs": self.n_inputs,
            "outputs": self.n_outputs,
            "generation": self.generation,
            "threshold": self.threshold,
            "next_species_id": self.next_species_id,
            "tracker": self.tracker.to_dict(),
            "species": [s.to_dict() for s in self.species],
            "genomes": [genome_to_dict(g) for g in self.genomes],
            "rng": self.rng.bit_generator.state,
        }

    @classmethod
    def from_dict(cls, obj: Any) -> Population:
        """Restore a population saved by :meth:`to_dict`; any problem is a SwarmtaiError."""
        try:
            if obj["format"] != FORMAT:
                raise SwarmtaiError(f"NEAT state has format {obj['format']!r}, expected {FORMAT}")
            rng = np.random.default_rng()
            if obj["rng"]["bit_generator"] != type(rng.bit_generator).__name__:
                raise SwarmtaiError(f"unsupported generator {obj['rng']['bit_generator']!r}")
            rng.bit_generator.state = obj["rng"]
            genomes = [genome_from_dict(g) for g in obj["genomes"]]
            pop = cls(
                int(obj["inputs"]),
                int(obj["outputs"]),
                NeatConfig.from_dict(obj["config"]),
                rng,
                initial=genomes,
            )
            pop.generation = int(obj["generation"])
            pop.threshold = float(obj["threshold"])
            pop.next_species_id = int(obj["next_species_id"])
            pop.tracker = InnovationTracker.from_dict(obj["tracker"])
            pop.species = [Species.from_dict(s) for s in obj["species"]]
        except SwarmtaiError:
            raise
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise SwarmtaiError(f"corrupt NEAT state: {type(exc).__name__}: {exc}") from exc
        return pop
