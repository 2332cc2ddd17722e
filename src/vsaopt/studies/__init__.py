"""Studies: the baseline and its readings, optimal stiffness, free motion, spring sizing,
realizable and motor-limited designs."""
