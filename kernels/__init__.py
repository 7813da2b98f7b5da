"""Taichi kernels of the swarm simulator (installed as ``swarmtai.kernels``).

- :mod:`~swarmtai.kernels.geometry` -- ray casting against discs and walls, arc kinematics;
- :mod:`~swarmtai.kernels.step` -- the fused world kernel: sense -> network -> act -> move ->
  energy -> record, for a whole batch of genomes x trials x robots.

Importing this package imports Taichi but never initialises it; :mod:`swarmtai.sim.backend` is
the one place that calls ``ti.init``.
"""
