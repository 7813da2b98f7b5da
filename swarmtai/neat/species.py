"""Speciation by compatibility distance (Stanley & Miikkulainen 2002, §3.3; NEAT4J's values)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from swarmtai.neat.config import NeatConfig
from swarmtai.neat.genome import Genome
from swarmtai.neat.genome_json import genome_from_dict, genome_to_dict


def compatibility(a: Genome, b: Genome, cfg: NeatConfig) -> float:
    """delta = c1 E / N + c2 D / N + c3 W (NEAT Eq. 1), over connection genes.

    E: excess genes (innovations beyond the other genome's largest), D: disjoint genes, W: mean
    absolute weight difference of matching genes, N: connection genes of the larger genome
    (at least 1).
    """
    wa = {c.innovation: c.weight for c in a.connections}
    wb = {c.innovation: c.weight for c in b.connections}
    if not wa and not wb:
        return 0.0
    max_a, max_b = max(wa, default=-1), max(wb, default=-1)
    cutoff = min(max_a, max_b)
    excess = disjoint = 0
    for innovation in wa.keys() ^ wb.keys():
        if innovation > cutoff:
            excess += 1
        else:
            disjoint += 1
    matching = wa.keys() & wb.keys()
    mean_diff = sum(abs(wa[i] - wb[i]) for i in matching) / len(matching) if matching else 0.0
    n = max(len(wa), len(wb), 1)
    return cfg.c1 * excess / n + cfg.c2 * disjoint / n + cfg.c3 * mean_diff


@dataclass
class Species:
    """A species: its representative (from the previous generation) and this generation's
    members (indices into the population). ``best_score`` is the best raw score any member ever
    had, ``best_average`` the best adjusted average of a generation, and ``last_improved`` the
    last generation that raised one of them (NEAT4J's stagnation rule, ``Specie.ageFitness``)."""

    id: int
    representative: Genome
    created: int
    best_score: float = float("-inf")
    last_improved: int = 0
    best_average: float = float("-inf")
    members: list[int] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "representative": genome_to_dict(self.representative),
            "created": self.created,
            "best_score": None if self.best_score == float("-inf") else self.best_score,
            "last_improved": self.last_improved,
            "best_average": None if self.best_average == float("-inf") else self.best_average,
            "members": list(self.members),
        }

    @classmethod
    def from_dict(cls, obj: dict[str, Any]) -> Species:
        best = obj["best_score"]
        average = obj.get("best_average")
        return cls(
            id=int(obj["id"]),
            representative=genome_from_dict(obj["representative"]),
            created=int(obj["created"]),
            best_score=float("-inf") if best is None else float(best),
            last_improved=int(obj["last_improved"]),
            best_average=float("-inf") if average is None else float(average),
            members=[int(m) for m in obj["members"]],
        )


def speciate(
    genomes: Sequence[Genome],
    species: list[Species],
    threshold: float,
    next_id: int,
    generation: int,
    cfg: NeatConfig,
) -> tuple[list[Species], int]:
    """Assign every genome to the first species (in id order) whose representative is closer
    than ``threshold``, else found a new species with it as representative. Species left without
    members are dropped. Returns the species and the next free species id."""
    for s in species:
        s.members = []
    current = list(species)
    for index, genome in enumerate(genomes):
        for s in current:
            if compatibility(genome, s.representative, cfg) < threshold:
                s.members.append(index)
                break
        else:
            current.append(
                Species(next_id, genome, generation, last_improved=generation, members=[index])
            )
            next_id += 1
    return [s for s in current if s.members], next_id


def adjust_threshold(threshold: float, n_species: int, cfg: NeatConfig) -> float:
    """Move the threshold by one step towards the target number of species (NEAT4J: +-0.1
    towards SPECIE.COUNT = 10, never below 0.1)."""
    if n_species < cfg.target_species:
        threshold -= cfg.threshold_step
    elif n_species > cfg.target_species:
        threshold += cfg.threshold_step
    return max(threshold, cfg.threshold_min)
