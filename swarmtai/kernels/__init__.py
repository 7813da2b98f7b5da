"""Taichi kernels of the swarm simulator: one model step per module, composed into one kernel.

- :mod:`~swarmtai.kernels.launch` -- :func:`~swarmtai.kernels.launch.run_step`, its arguments
  and its two layouts (world-parallel on the CPU, robot-parallel phases on a GPU);
- :mod:`~swarmtai.kernels.world` -- one step of one world, composed from the steps below, and a
  world's time loop;
- the model, in docs/model.md's order: :mod:`~swarmtai.kernels.sense` (1),
  :mod:`~swarmtai.kernels.network` (2), :mod:`~swarmtai.kernels.motion` (3, 4 and 6),
  :mod:`~swarmtai.kernels.collide` (5), :mod:`~swarmtai.kernels.station` (7),
  :mod:`~swarmtai.kernels.energy` (8), :mod:`~swarmtai.kernels.record` (9);
- the machinery: :mod:`~swarmtai.kernels.rings` (ray rings against discs),
  :mod:`~swarmtai.kernels.grid` (the neighbour grid), :mod:`~swarmtai.kernels.geometry` (ray
  casting, arc kinematics), :mod:`~swarmtai.kernels.state` (a world's state in the arrays or in
  a thread's variables), :mod:`~swarmtai.kernels.constants` (rule codes, a launch's constants),
  :mod:`~swarmtai.kernels.activation` (the nodes' sigmoid and tanh, for a robot or a swarm's
  vector of lanes).

The kernels import nothing from swarmtai but each other and the simulator's contract
(:mod:`swarmtai.world.layout`, :mod:`swarmtai.world.params`, :mod:`swarmtai.world.result`,
:mod:`swarmtai.world.states`).
Importing this package imports Taichi but never initialises it; :mod:`swarmtai.sim.backend` is
the one place that calls ``ti.init``.
"""
