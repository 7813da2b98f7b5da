"""The world contract: what the simulators, the kernels, the tasks, the behaviour measures and
the configuration agree on, in plain NumPy (the bottom floor: it imports nothing of swarmtai's
above it).

- :mod:`~swarmtai.world.layout` -- the world's spec (``WorldSpec``): sensor rings, ray angles
  and the network's input slots;
- :mod:`~swarmtai.world.params` -- physical parameters (docs/model.md);
- :mod:`~swarmtai.world.result` -- what a simulation returns;
- :mod:`~swarmtai.world.states` -- the sensor-effector states the generic measures sample.

Nothing is imported eagerly.
"""
