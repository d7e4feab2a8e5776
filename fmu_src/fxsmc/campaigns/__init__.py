"""Many runs: Dask campaigns (campaign), the documented studies and the Pareto front
(studies, pareto), `fxsmc tune` (tune, tune_report), `fxsmc bench` and `fxsmc reproduce`."""
