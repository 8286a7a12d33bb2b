"""Benchmarks of every stage, and the physics cross-check of the analytic reward.

python -m bench [--quick]     # every stage's speed -> docs/benchmarks.json, docs/benchmarks.md
python -m bench.physics       # the analytic slip/jam model against PyBullet -> docs/physics.md

``bench/__main__.py`` is the harness (stages in ``_stages.py``, measurement in ``_measure.py``,
the report in ``_report.py``); ``physics.py`` is the cross-check, on the PyBullet door and
compliant gripper of ``planning.bullet`` (tables and plot in ``_physics_report.py``). The other
``bench_*.py`` scripts are the stages' own detailed benchmarks.
"""
