"""Offspring allocation and selection within species (NEAT §3.3; DESIGN.md §5)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from swarmtai.neat.config import NeatConfig
from swarmtai.neat.crossover import crossover
from swarmtai.neat.genome import Genome
from swarmtai.neat.innovation import InnovationTracker
from swarmtai.neat.mutation import mutate
from swarmtai.neat.species import Species


def allocate_offspring(shared: Sequence[float], sizes: Sequence[int], total: int) -> list[int]:
    """Offspring per species in proportion to its mean shared score, summing to ``total``.

    Largest-remainder rounding (ties to the earlier species). When every species' share is 0
    (all scores equal) offspring are in proportion to the species' sizes instead.
    """
    weights = np.asarray(shared, np.float64)
    if not np.any(weights > 0):
        weights = np.asarray(sizes, np.float64)
    quota = weights / weights.sum() * total
    counts = np.floor(quota).astype(int)
    remainder = quota - counts
    order = sorted(range(len(counts)), key=lambda i: (-remainder[i], i))
    for i in order[: total - int(counts.sum())]:
        counts[i] += 1
    return [int(c) for c in counts]


def shared_scores(scores: npt.NDArray[np.float64], species: Sequence[Species]) -> list[float]:
    """Mean shared score per species: scores shifted so the worst is 0, divided by the species'
    size (fitness sharing, NEAT Eq. 2) and summed over members - i.e. the mean shifted score."""
    low = float(scores.min())
    return [float(np.sum(scores[s.members] - low)) / len(s.members) for s in species]


def tournament(
    pool: Sequence[int], scores: npt.NDArray[np.float64], rng: np.random.Generator, k: int
) -> int:
    """Index of the best of ``k`` members drawn with replacement from ``pool`` (first drawn wins
    ties)."""
    picks = [pool[int(rng.integers(len(pool)))] for _ in range(k)]
    best = picks[0]
    for p in picks[1:]:
        if scores[p] > scores[best]:
            best = p
    return best


def breed_species(
    members: Sequence[int],
    count: int,
    genomes: Sequence[Genome],
    scores: npt.NDArray[np.float64],
    rng: np.random.Generator,
    cfg: NeatConfig,
    tracker: InnovationTracker,
) -> list[Genome]:
    """``count`` offspring of one species: its elites unchanged, then children of parents drawn
    by tournaments from the top ``survival_threshold`` of the species; each child is a crossover
    with probability ``crossover_fraction`` and a mutated copy otherwise."""
    ranked = sorted(members, key=lambda i: (-scores[i], i))
    elites = ranked[: min(cfg.elitism, count)]
    children = [genomes[i] for i in elites]
    pool = ranked[: max(1, int(np.ceil(cfg.survival_threshold * len(ranked))))]
    while len(children) < count:
        first = tournament(pool, scores, rng, cfg.tournament_size)
        if len(pool) > 1 and rng.random() < cfg.crossover_fraction:
            second = tournament(pool, scores, rng, cfg.tournament_size)
            if scores[second] > scores[first]:
                first, second = second, first
            children.append(crossover(genomes[first], genomes[second], rng, cfg))
        else:
            children.append(mutate(genomes[first], rng, cfg, tracker))
    return children
