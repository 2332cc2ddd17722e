"""Physics: springs, stiffness profiles, trajectories, losses, motors, the model and the designs
(one module each). Written once for numpy and CasADi."""
