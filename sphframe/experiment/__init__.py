"""The experiment: configuration as validated data (``config``: pydantic models assembled from the
installed plugins, YAML/TOML loading, ``--set`` overrides), the scene primitives, each owning its model
(``primitives``, ``flume``), the particles they make (``scene``) and the named physics presets
(``presets``)."""
