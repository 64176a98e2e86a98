"""A run: the model (particles, physics, time step: what a checkpoint saves) and the simulation around
its time loop (probes, the HDF5 output and its XDMF index, checkpoints, the early-warning monitor, the
flume's return pump, signals)."""
