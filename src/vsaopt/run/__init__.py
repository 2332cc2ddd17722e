"""Run: the problem kinds' runner, sweeps and their store; solve, then hand results to
vsaopt.reports."""
