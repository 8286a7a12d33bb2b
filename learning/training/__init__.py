"""The training harness that every model and the geometry front-end share.

One job per module:

- :mod:`~learning.training.schedule`: the phases a model trains in, the cosine learning rate,
  the KL annealing and each epoch's random stream (pure functions of the step, the epoch, the
  seed);
- :mod:`~learning.training.budget`: the step-budget arithmetic that turns a configuration as
  requested into the one a run trains at (pure functions);
- :mod:`~learning.training.plan`: the checks made before a run starts (configuration, data,
  run directory, resume), changing nothing on disk;
- :mod:`~learning.training.loop`: the epoch loop, its optimiser steps and validation;
- :mod:`~learning.training.run_dir`: a run directory's files (``config.json``,
  ``metrics.jsonl``, the checkpoints) and the rules that keep them consistent when a run is
  killed and resumed.

``python -m learning.train`` (learning/train.py) is the command line over them.
"""
