"""Analysis of many runs, as in the paper's §3.3-3.5, §4.3-4.5 and §5.4.

- :mod:`~swarmtai.analysis.collection` -- load a folder of runs grouped by method;
- :mod:`~swarmtai.analysis.fitness` -- best-so-far trajectories, per-run highest fitness,
  Mann-Whitney U tests;
- :mod:`~swarmtai.analysis.exploration` -- 2-D histograms of the explored behaviour space;
- :mod:`~swarmtai.analysis.som` -- Kohonen maps of behaviour vectors and region shares (Table 1);
- :mod:`~swarmtai.analysis.complexity` -- least complex individual per fitness level
  (Tables 2-3);
- :mod:`~swarmtai.analysis.quality` -- QD-score, coverage and the best fitness per cell of a
  fixed behaviour grid, for every method;
- :mod:`~swarmtai.analysis.plots` -- matplotlib figures of all of the above;
- :mod:`~swarmtai.analysis.report` -- ``swarmtai report``: figures as PNG, tables as Markdown/CSV;
- :mod:`~swarmtai.analysis.report_tables` -- the report's tables;
- :mod:`~swarmtai.analysis.paper` -- the paper's numbers and claims (``paper.toml``, and the
  claims files of the extension and variants studies);
- :mod:`~swarmtai.analysis.evidence` -- effect sizes, intervals, the smallest reachable p and
  power;
- :mod:`~swarmtai.analysis.checks` -- the comparison's rows and verdicts, the numbers and tables
  checked;
- :mod:`~swarmtai.analysis.claim_tests` -- the tests of the paper's claims;
- :mod:`~swarmtai.analysis.share_claims` -- the claims about shares of runs;
- :mod:`~swarmtai.analysis.comparison` -- our runs against those claims, with verdicts.

None of these modules imports the simulator; of the run directory they read only
:mod:`swarmtai.runs.read`.
"""

from swarmtai.analysis.collection import RunSet, load_runs, method_label
from swarmtai.analysis.complexity import ComplexityRow, complexity_table
from swarmtai.analysis.exploration import exploration_histogram
from swarmtai.analysis.fitness import (
    best_so_far,
    compare_methods,
    highest_fitness,
    mann_whitney,
)
from swarmtai.analysis.som import BehaviourMap, train_map

__all__ = [
    "BehaviourMap",
    "ComplexityRow",
    "RunSet",
    "best_so_far",
    "compare_methods",
    "complexity_table",
    "exploration_histogram",
    "highest_fitness",
    "load_runs",
    "mann_whitney",
    "method_label",
    "train_map",
]
