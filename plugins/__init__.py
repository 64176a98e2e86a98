"""sphframe's standard physics, shipped as plugins (import name ``sphframe_plugins``).

Each module registers its classes through the ``sphframe`` entry-point group declared in
``pyproject.toml`` -- the same path a third-party package uses.  A new kernel, viscosity, boundary,
integrator, probe or wavemaker goes in the matching module here (or in your own package).
"""
