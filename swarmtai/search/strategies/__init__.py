"""Search strategies: what NEAT selects on (paper §2.2-2.3, §3.2, §5; docs/evolution.md).

- :mod:`~swarmtai.search.strategies.base` -- what a strategy declares (:class:`Strategy`);
- :mod:`~swarmtai.search.strategies.fitness` -- Fit, the task fitness (§3.2, §4.2);
- :mod:`~swarmtai.search.strategies.random_scores` -- Random, the baseline (§3.2);
- :mod:`~swarmtai.search.strategies.novelty_search` -- NS, novelty search (Eq. 1);
- :mod:`~swarmtai.search.strategies.pmcns` -- PMCNS (§5.1, Eq. 9-10);
- :mod:`~swarmtai.search.strategies.scalarization` -- linear scalarization (§5.2, Eq. 11-12);
- :mod:`~swarmtai.search.strategies.mcns` -- MCNS, a fixed minimal criterion (§2.2);
- :mod:`~swarmtai.search.strategies.multiobjective` -- novelty-based multiobjectivisation
  (§2.2), Pareto ranks on (fitness, novelty);
- :mod:`~swarmtai.search.strategies.nslc` -- novelty search with local competition;
- :mod:`~swarmtai.search.strategies.pareto` -- Pareto ranks made NEAT's scores;
- :mod:`~swarmtai.search.strategies.map_elites` -- MAP-Elites, a grid of elites.

:data:`STRATEGIES` is the registry: a new strategy is its module, one line here and its tests.
"""

from __future__ import annotations

from swarmtai.errors import SwarmtaiError
from swarmtai.search.strategies.base import Generation, SearchContext, Strategy
from swarmtai.search.strategies.fitness import Fitness
from swarmtai.search.strategies.map_elites import MapElites
from swarmtai.search.strategies.mcns import Mcns
from swarmtai.search.strategies.multiobjective import NoveltyMultiobjective
from swarmtai.search.strategies.novelty_search import NoveltySearch
from swarmtai.search.strategies.nslc import Nslc
from swarmtai.search.strategies.pmcns import Pmcns
from swarmtai.search.strategies.random_scores import RandomScores
from swarmtai.search.strategies.scalarization import Scalarization

STRATEGIES: dict[str, type[Strategy]] = {
    s.name: s
    for s in (
        Fitness,
        RandomScores,
        NoveltySearch,
        Pmcns,
        Scalarization,
        Mcns,
        NoveltyMultiobjective,
        Nslc,
        MapElites,
    )
}

OPTION_OWNERS: dict[str, str] = {
    key: name for name, s in STRATEGIES.items() for key in s.option_keys()
}
"""Each strategy option's key of ``[search]`` -> the strategy it belongs to."""
assert len(OPTION_OWNERS) == sum(len(s.option_keys()) for s in STRATEGIES.values()), (
    "two strategies declare the same [search] key"
)


def get_strategy(name: str) -> type[Strategy]:
    """The strategy ``name``; a user error naming the known ones if there is none."""
    if name not in STRATEGIES:
        raise SwarmtaiError(f"search.mode must be one of {', '.join(STRATEGIES)}, got {name!r}")
    return STRATEGIES[name]


__all__ = [
    "OPTION_OWNERS",
    "STRATEGIES",
    "Generation",
    "SearchContext",
    "Strategy",
    "get_strategy",
]
