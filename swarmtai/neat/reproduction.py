"""Offspring allocation and selection within species (NEAT §3.3; NEAT4J's rules as the paper's
authors ran them, docs/original-code.md)."""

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


def shifted_scores(scores: npt.NDArray[np.float64], cfg: NeatConfig) -> npt.NDArray[np.float64]:
    """The scores offspring are allocated on: raw, as NEAT4J allocates them, unless some score is
    negative (or ``score_shift = "always"``), when they are shifted so the worst is 0. Every
    scoring mode of the paper (fitness, novelty, PMCNS, scalarization, random) is >= 0."""
    if cfg.score_shift == "always" or float(scores.min()) < 0.0:
        return scores - float(scores.min())
    return scores


def age_factor(age: int, cfg: NeatConfig) -> float:
    """NEAT4J's ``adjustFitness``: x0.7 for a species older than 80 generations, x1.2 for one
    younger than 10, x1 otherwise."""
    if age > cfg.old_age:
        return cfg.old_penalty
    if age < cfg.youth_age:
        return cfg.youth_boost
    return 1.0


def shared_scores(adjusted: npt.NDArray[np.float64], species: Sequence[Species]) -> list[float]:
    """Mean adjusted score per species: the members' adjusted scores divided by the species'
    size (fitness sharing, NEAT Eq. 2) and summed over members."""
    return [float(np.sum(adjusted[s.members])) / len(s.members) for s in species]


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
    with probability ``crossover_fraction`` (then mutated, with ``mutate_crossover_children``)
    and a mutated copy otherwise."""
    ranked = sorted(members, key=lambda i: (-scores[i], i))
    elites = ranked[: min(cfg.elitism, count)]
    children = [genomes[i] for i in elites]
    pool = ranked[: max(1, int(np.ceil(cfg.survival_threshold * len(ranked))))]
    while len(children) < count:
        first = tournament(pool, scores, rng, cfg.tournament_size)
        second = None
        if len(pool) > 1 and rng.random() < cfg.crossover_fraction:
            second = tournament(pool, scores, rng, cfg.tournament_size)
        children.append(child_of(genomes, scores, first, second, rng, cfg, tracker))
    return children


def child_of(
    genomes: Sequence[Genome],
    scores: Sequence[float] | npt.NDArray[np.float64],
    first: int,
    second: int | None,
    rng: np.random.Generator,
    cfg: NeatConfig,
    tracker: InnovationTracker,
) -> Genome:
    """One child: the crossover of parents ``first`` and ``second`` (the higher-scoring as the
    fitter, ties to ``first``), mutated too with ``mutate_crossover_children``; a mutated copy of
    ``first`` when there is no ``second``."""
    if second is None:
        return mutate(genomes[first], rng, cfg, tracker)
    if scores[second] > scores[first]:
        first, second = second, first
    child = crossover(genomes[first], genomes[second], rng, cfg)
    if cfg.mutate_crossover_children:
        child = mutate(child, rng, cfg, tracker)
    return child


def offspring_of(
    parents: Sequence[Genome],
    fitness: Sequence[float],
    count: int,
    rng: np.random.Generator,
    cfg: NeatConfig,
    tracker: InnovationTracker,
) -> list[Genome]:
    """``count`` children of ``parents`` drawn uniformly, with NEAT's operators: each a
    crossover of two drawn parents (the fitter as the first, ties to the first drawn) with
    probability ``crossover_fraction``, then mutated with ``mutate_crossover_children``, and a
    mutated copy otherwise -- :func:`breed_species`' variation without its selection (MAP-Elites,
    Mouret & Clune 2015: parents drawn uniformly from the grid's elites)."""
    if not parents:
        raise ValueError("offspring need at least one parent")
    children = []
    for _ in range(count):
        first, second = int(rng.integers(len(parents))), None
        if len(parents) > 1 and rng.random() < cfg.crossover_fraction:
            second = int(rng.integers(len(parents)))
        children.append(child_of(parents, fitness, first, second, rng, cfg, tracker))
    return children
