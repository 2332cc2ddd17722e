"""Faster SX arithmetic for the NLP builds (issue 14): the same expressions, less overhead.

CasADi's Python operators (``x * y`` on SX) go through SWIG's overload resolution, which
first tries to read the other operand as a DM, a sparse matrix and a numpy array before it
settles on SX: about 20-30 us per operation whatever the size, against 5 us for
``SX.binary(op, x, y)``, the function the operators end in (CasADi's ``times``, ``plus``,
``minus`` and ``rdivide`` on SX are ``SX.binary`` with OP_MUL, OP_ADD, OP_SUB, OP_DIV).
A build is a few thousand such operations (vsaopt.ocp.builders), so they were most of it.

``install()`` replaces SX's ``+ - * /`` (and their reflected forms) by methods that call
``SX.binary`` directly when the other operand is an SX, a DM or a Python number (converted
to an SX constant, as the overload resolution does) and hand every other operand (numpy
arrays and scalars, MX, ...) to CasADi's own method. The graph built is CasADi's own, node
for node: tests/test_fast_sx.py checks that the NLPs of every design, transcription,
objective, stiffness mode, drive form and loss setting serialize to the same bytes with and
without it. It is installed once, when vsaopt.ocp.nlp (the NLP collector) is imported;
``uninstall()`` restores CasADi's methods.
"""

from __future__ import annotations

import casadi as ca

#: operator name -> (CasADi opcode, reflected: the other operand comes first)
_OPERATORS = {
    "__add__": (ca.OP_ADD, False),
    "__radd__": (ca.OP_ADD, True),
    "__sub__": (ca.OP_SUB, False),
    "__rsub__": (ca.OP_SUB, True),
    "__mul__": (ca.OP_MUL, False),
    "__rmul__": (ca.OP_MUL, True),
    "__truediv__": (ca.OP_DIV, False),
    "__rtruediv__": (ca.OP_DIV, True),
}
_ORIGINAL: dict[str, object] = {}


def _fast(op: int, reflected: bool, original):
    binary, sx, dm = ca.SX.binary, ca.SX, ca.DM

    def method(x, y):
        ty = type(y)
        if ty is float or ty is int:
            y = sx(y)
        elif ty is not sx and ty is not dm:
            return original(x, y)
        return binary(op, y, x) if reflected else binary(op, x, y)

    method.__name__ = original.__name__
    method.__doc__ = original.__doc__
    method.__wrapped__ = original
    return method


def install() -> None:
    """Replace SX's arithmetic operators by the direct calls (idempotent)."""
    if _ORIGINAL:
        return
    for name, (op, reflected) in _OPERATORS.items():
        original = getattr(ca.SX, name)
        _ORIGINAL[name] = original
        setattr(ca.SX, name, _fast(op, reflected, original))


def uninstall() -> None:
    """Restore CasADi's own operators."""
    for name, original in _ORIGINAL.items():
        setattr(ca.SX, name, original)
    _ORIGINAL.clear()


def installed() -> bool:
    return bool(_ORIGINAL)


def vec(x):
    """``casadi.vec(x)``; an SX column is returned as it is (CasADi's vec would wrap the
    same expression in a new object, through the same slow overload resolution). The
    builders never assign into an SX, so sharing the object is safe there."""
    if type(x) is ca.SX and x.size2() == 1:
        return x
    return ca.vec(x)
