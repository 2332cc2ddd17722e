"""The named problems (TOML files), shipped as the package data of vsaopt.problems."""
