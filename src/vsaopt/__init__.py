"""vsaopt: energy-optimal stiffness for antagonistic and series elastic actuators.

Reproduces and extends Laffranchi et al., "Antagonistic and Series Elastic Actuators:
a Comparative Analysis on the Energy Consumption" (IROS 2009).
"""

__version__ = "0.1.0"
