"""Tasks: the motion a design must carry, its events, inertia schedule, window and references."""
