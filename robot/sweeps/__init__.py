"""Parameter sweeps on the simulated hand: torque maps (Fig. 2.15-2.16), SPCM lift maps (Fig. 4.9)
and object sweeps (Fig. 5.1, 5.5). Every sweep takes ``map_fn`` so callers can run the cells in
parallel (see :mod:`robot.sweeps.common`); importing this package does not load MuJoCo."""
