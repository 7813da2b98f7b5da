"""swarmtai: NEAT + novelty search over a batched Taichi swarm simulator.

Reproduces Gomes, Urbano & Christensen, *Evolution of Swarm Robotics Systems with Novelty
Search*, Swarm Intelligence 7 (2013).

Start with :mod:`swarmtai.api`, the public API the notebooks use. The parts:

- :mod:`swarmtai.neat` -- NEAT: genomes, genome and population JSON, phenotypes, mutation,
  crossover, species, the population (task-agnostic; never imports the simulator).
- :mod:`swarmtai.search` -- novelty search (k-NN, archive) and the registry of search
  strategies (the paper's scoring modes, MCNS, multiobjectivisation, NSLC, MAP-Elites).
- :mod:`swarmtai.tasks` -- aggregation and resource sharing: placement, fitness, behaviours.
- :mod:`swarmtai.behaviours` -- the behaviour measures as a registry: the paper's and the
  generic ones (GECCO 2013).
- :mod:`swarmtai.world` -- the world contract (``WorldSpec``, parameters, results, states), the
  bottom floor every other part builds on.
- :mod:`swarmtai.kernels` -- the Taichi kernels: one module per model step, one kernel.
- :mod:`swarmtai.sim` -- the Taichi front end and the NumPy reference; the one ``ti.init``.
- :mod:`swarmtai.evolve`, :mod:`swarmtai.runs` -- the evolution loop and the run directory.
- :mod:`swarmtai.analysis` -- many-run analysis, ``report`` and the paper comparison.
- :mod:`swarmtai.sweep`, :mod:`swarmtai.reproduce` -- runs on Ray, and the studies.
- :mod:`swarmtai.cli` -- the ``swarmtai`` command.
"""

__version__ = "0.1.0"
