"""Studies built on the closed loop: the §7.4 flights and their metrics (:mod:`~octospar.studies.flights`),
the §5.3 estimation experiment, the UKF grid search, Bayesian tuning (:mod:`~octospar.studies.tuning`),
Monte Carlo campaigns (:mod:`~octospar.studies.campaign`) and the benchmarks (:mod:`~octospar.studies.bench`)."""
