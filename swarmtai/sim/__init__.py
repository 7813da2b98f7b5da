"""The simulator front end.

- :mod:`~swarmtai.sim.params` -- physical parameters (docs/model.md);
- :mod:`~swarmtai.sim.layout` -- sensor rings and input slots;
- :mod:`~swarmtai.sim.result` -- what a simulation returns;
- :mod:`~swarmtai.sim.backend` -- the one ``ti.init``;
- :mod:`~swarmtai.sim.taichi_sim` -- the batched Taichi simulator;
- :mod:`~swarmtai.sim.reference` -- the NumPy reference simulator.

Nothing is imported eagerly: ``import swarmtai.sim`` does not import Taichi.
"""
