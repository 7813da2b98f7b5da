"""swarmtai: NEAT + novelty search over a batched Taichi swarm simulator.

Reproduces Gomes, Urbano & Christensen, *Evolution of Swarm Robotics Systems with Novelty
Search*, Swarm Intelligence 7 (2013).

Start with :mod:`swarmtai.api`, the public API the notebooks use. The parts:

- :mod:`swarmtai.neat` -- NEAT: genomes, genome and population JSON, phenotypes, mutation,
  crossover, species, the population (task-agnostic; never imports the simulator).
- :mod:`swarmtai.search` -- novelty search (k-NN, archive) and the scoring modes (fitness,
  random, novelty, PMCNS, linear scalarization).
- :mod:`swarmtai.tasks` -- aggregation and resource sharing: placement, fitness, behaviours.
- :mod:`swarmtai.sim` -- the simulator's contract (``WorldSpec``), parameters, the Taichi front
  end and the NumPy reference; the one ``ti.init``.
- :mod:`swarmtai.kernels` -- the Taichi kernels: one module per model step, one kernel.
- :mod:`swarmtai.evolve`, :mod:`swarmtai.runs` -- the evolution loop and the run directory.
- :mod:`swarmtai.analysis` -- many-run analysis, ``report`` and the paper comparison.
- :mod:`swarmtai.sweep`, :mod:`swarmtai.reproduce` -- runs on Ray, and the studies.
- :mod:`swarmtai.cli` -- the ``swarmtai`` command.
"""

__version__ = "0.1.0"
