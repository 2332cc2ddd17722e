"""What only the paper needs, over the composed results (vsaopt.compose): its Table III beside
the energies computed, each energy's role (calibrated, a prediction, a reference)."""
