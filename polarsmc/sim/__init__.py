"""The simulator: validated parameters, the named data of the compiled loop, the plant
and its integrators, the sampled and continuous closed loops, :func:`simulate` and its
:class:`SimResult` with per-run metrics.  Imports the model and the laws, never the
studies or the outputs."""
