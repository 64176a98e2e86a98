"""The compiled core: struct-of-arrays particles, the build context (constants frozen into compiled
code), the cell list and Verlet list, and the composition of the chosen plugins and equation terms into
specialised numba loops (``engine``, ``terms``).  Imports only the plugin contracts below it
(``sphframe.interfaces``, ``sphframe.registry``)."""
