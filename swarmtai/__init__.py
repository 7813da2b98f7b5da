"""swarmtai: NEAT + novelty search over a batched Taichi swarm simulator.

Reproduces Gomes, Urbano & Christensen, *Evolution of Swarm Robotics Systems with Novelty
Search*, Swarm Intelligence 7 (2013).

Subpackages:

- :mod:`swarmtai.neat` -- genomes, genome JSON, phenotype compilation (task-agnostic).
- :mod:`swarmtai.tasks` -- aggregation and resource sharing: placement, fitness, behaviours.
- :mod:`swarmtai.sim` -- the simulator front end (Taichi backend and NumPy reference).
- :mod:`swarmtai.kernels` -- the Taichi kernels (the fused step).
"""

__version__ = "0.1.0"
