"""Core: errors, typed fields, energy conventions, the paper's parameters. Imports nothing of
vsaopt above it."""
