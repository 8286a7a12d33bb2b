"""``python -m learning.experiments``: see learning/experiments/cli.py."""

from doors.cli import needs_extra, run_cli

with needs_extra(__name__, "learning"):  # without it, python -m learning.experiments says so
    from learning.experiments.cli import main

if __name__ == "__main__":
    run_cli(main, "learning")
