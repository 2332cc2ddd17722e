"""The two actuator designs of Section III, written once for numpy and CasADi SX."""
