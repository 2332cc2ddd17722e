"""Transitional alias: the loss physics lives in the model layer, vsaopt.losses."""

from vsaopt.losses import (  # noqa: F401
    ActuatorLosses,
    MotorLosses,
    electrical_power,
    impulse_works,
    loss_power,
    motor_force,
)
