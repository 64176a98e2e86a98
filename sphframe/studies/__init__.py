"""Many runs of one experiment: sweeps on Dask (``sweep``), the convergence advisor (``converge``, on
the GCI of ``convergence``), stability maps (``stability``) and accuracy-against-cost studies
(``study``)."""
