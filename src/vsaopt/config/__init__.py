"""Config: typed settings (the schema), problem files, the specs built from them. Loads neither
CasADi nor the solvers."""
