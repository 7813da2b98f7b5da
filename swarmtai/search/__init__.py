"""Novelty search and the scoring modes (paper §2.3, §3.2, §5; docs/evolution.md).

- :mod:`~swarmtai.search.novelty` -- k-NN sparseness and the archive;
- :mod:`~swarmtai.search.scoring` -- fitness, random, novelty, PMCNS, scalarization.
"""

from swarmtai.search.novelty import Archive, novelty
from swarmtai.search.scoring import MODES, NOVELTY_MODES, Scorer, minimal_criterion

__all__ = ["MODES", "NOVELTY_MODES", "Archive", "Scorer", "minimal_criterion", "novelty"]
