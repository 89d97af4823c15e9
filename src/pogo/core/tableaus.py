"""Coefficients of the embedded Runge–Kutta–Nyström pairs used in stance.

References
----------
.. [1] J. R. Dormand, M. E. A. El-Mikkawy, P. J. Prince, "High-order embedded
   Runge-Kutta-Nystrom formulae", IMA J. Numer. Anal. 7 (1987) 423-430.
"""

import json
from importlib import resources

import numpy as np

from pogo.core import codes


def _load():
    text = resources.files("pogo.core").joinpath("rkn_tableaus.json").read_text()
    raw = json.loads(text)
    out = {}
    for name, key, embedded_order in (
        ("rkn86", "DPRKN8", 6),
        ("rkn1210", "DPRKN12", 10),
    ):
        table = raw[key]
        a = np.ascontiguousarray(table["A"], dtype=np.float64)
        b = np.ascontiguousarray(table["B"], dtype=np.float64)
        fsal = bool(table["C"][-1] == 1.0 and np.array_equal(a[-1], b))
        out[name] = {
            "a": a,
            "b": b,
            "bp": np.ascontiguousarray(table["BP"], dtype=np.float64),
            # The file stores the difference between the two solutions' weights,
            # so these give the local error estimate directly.
            "bt": np.ascontiguousarray(table["BT"], dtype=np.float64),
            "bpt": np.ascontiguousarray(table["BPT"], dtype=np.float64),
            "c": np.ascontiguousarray(table["C"], dtype=np.float64),
            "embedded_order": embedded_order,
            "fsal": fsal,
        }
    return out


TABLEAUS = _load()

METHOD_IDS = {
    "rkn86": codes.METHOD_RKN86,
    "rkn1210": codes.METHOD_RKN1210,
    "euler": codes.METHOD_EULER,
    "rk4": codes.METHOD_RK4,
}
ADAPTIVE_METHODS = ("rkn86", "rkn1210")
FIXED_STEP_METHODS = ("euler", "rk4")
