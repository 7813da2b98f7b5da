"""The simulator front end, above the kernels: both simulators take their world from the
contract in :mod:`swarmtai.world`.

- :mod:`~swarmtai.sim.backend` -- the one ``ti.init``;
- :mod:`~swarmtai.sim.taichi_sim` -- the batched Taichi simulator;
- :mod:`~swarmtai.sim.held` -- a simulator held between calls of one configuration;
- :mod:`~swarmtai.sim.levels` -- the batch levels a simulator compiles for;
- :mod:`~swarmtai.sim.reference` -- the NumPy reference simulator.

Nothing is imported eagerly: ``import swarmtai.sim`` does not import Taichi.
"""
