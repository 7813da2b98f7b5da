"""Novelty search and the search strategies (paper §2.3, §3.2, §5; docs/evolution.md).

- :mod:`~swarmtai.search.novelty` -- k-NN sparseness and the archive;
- :mod:`~swarmtai.search.weighting` -- weighted and scaled behaviour components (§6.1);
- :mod:`~swarmtai.search.schedule` -- scalarization's rho over a run (§6.1);
- :mod:`~swarmtai.search.strategies` -- the registry of search strategies (one module each): the
  paper's, MCNS, multiobjectivisation, NSLC and MAP-Elites.
"""

from swarmtai.search.novelty import Archive, novelty
from swarmtai.search.strategies import STRATEGIES, Strategy, get_strategy

__all__ = ["STRATEGIES", "Archive", "Strategy", "get_strategy", "novelty"]
