"""Writes :mod:`pogo.core.rkn_kernels`, the unrolled RKN steps, from the tableaus.

Each stage of a pair is written out with its coefficients as literals, so the
stage accelerations stay in registers and the zero coefficients are gone. Two
functions per pair share one body text: a narrow one that steps one column of
the lane buffer, and a wide one that steps all ``LANES`` columns in a loop the
compiler turns into vector instructions. The buffer's row length is a
constant, so the compiler can see that the rows do not overlap. Since the two
bodies are the same text, a run gets the same numbers in either.

Run ``python tools/kernelgen.py`` after changing a tableau or the buffer
layout; a test checks that the module on disk is what this writes. It is a
development tool, not part of the installed package.
"""

import importlib.util
import sys
from pathlib import Path

LANES = 32
"""Columns of the lane buffer: runs a batch steps in lockstep."""

# Rows of the lane buffer: the step a lane asks for, then the step it gets.
ROWS = (
    "x", "y", "xdot", "ydot", "accel_x", "accel_y", "step", "k_over_m", "leg_length",
    "gravity", "inv_pos_scale", "inv_vel_scale",
    "new_x", "new_y", "new_xdot", "new_ydot", "last_x", "last_y", "error", "omega",
    "specific_energy",
)
ROW = {name: i for i, name in enumerate(ROWS)}

_PAIRS = (("rkn86", "86"), ("rkn1210", "1210"))
_HEADER = '''"""Unrolled RKN steps on the lane buffer. Written by tools/kernelgen.py: do not edit.

Buffer row ``r``, column ``c`` is element ``r * {lanes} + c``; the rows are
{rows}.
"""

import math

from numba import njit

'''


def _wrap(head, terms):
    """``head`` followed by the sum of ``terms``, wrapped in parentheses under 100 columns."""
    text = head + " + ".join(terms)
    if len(text) <= 100:
        return [text]
    lines = []
    line = head + "("
    pad = " " * len(line)
    for i, term in enumerate(terms):
        piece = term + (")" if i == len(terms) - 1 else " +")
        if len(line) + len(piece) + 1 > 100 and line.strip() not in ("", head.strip() + " ("):
            lines.append(line.rstrip())
            line = pad
        line += piece + " "
    lines.append(line.rstrip())
    return lines


def _weighted(weights, names):
    return ["0.0"] + [f"{float(w)!r} * {n}" for w, n in zip(weights, names, strict=True)
                      if w != 0.0]


def _body(pair, column, indent):
    """Statements of one step for the lane in column ``column`` (an expression)."""
    from pogo.core.tableaus import TABLEAUS

    table = TABLEAUS[pair]
    a, c = table["a"], table["c"]
    stages = c.shape[0]

    def cell(name):
        return f"buffer[{ROW[name] * LANES} + {column}]"

    pad = " " * indent
    out = [f"{pad}{v} = {cell(name)}" for v, name in (
        ("x", "x"), ("y", "y"), ("vx", "xdot"), ("vy", "ydot"), ("ax0", "accel_x"),
        ("ay0", "accel_y"), ("h", "step"), ("k_over_m", "k_over_m"),
        ("leg_length", "leg_length"), ("gravity", "gravity"), ("inv_pos_scale", "inv_pos_scale"),
        ("inv_vel_scale", "inv_vel_scale"))]
    out.append(f"{pad}h2 = h * h")
    for i in range(1, stages):
        for axis in ("x", "y"):
            names = [f"a{axis}{j}" for j in range(i)]
            out += _wrap(f"{pad}s{axis} = ", _weighted(a[i, :i], names))
        node = float(c[i])
        out.append(f"{pad}px = x + {node!r} * h * vx + h2 * sx")
        out.append(f"{pad}py = y + {node!r} * h * vy + h2 * sy")
        out.append(f"{pad}f = k_over_m * (leg_length / math.sqrt(px * px + py * py) - 1.0)")
        out.append(f"{pad}ax{i} = f * px")
        out.append(f"{pad}ay{i} = f * py - gravity")
    for name, key in (("pos", "b"), ("vel", "bp"), ("err", "bt"), ("err_v", "bpt")):
        for axis in ("x", "y"):
            out += _wrap(f"{pad}{name}_{axis} = ",
                         _weighted(table[key], [f"a{axis}{i}" for i in range(stages)]))
    last = stages - 1
    out += [
        f"{pad}nx = x + h * vx + h2 * pos_x",
        f"{pad}ny = y + h * vy + h2 * pos_y",
        f"{pad}nvx = vx + h * vel_x",
        f"{pad}nvy = vy + h * vel_y",
        f"{pad}ex = h2 * err_x",
        f"{pad}ey = h2 * err_y",
        f"{pad}evx = h * err_v_x",
        f"{pad}evy = h * err_v_y",
        # what step control and bookkeeping want at the new point (as in pogo.core.dynamics)
        f"{pad}length = math.sqrt(nx * nx + ny * ny)",
        f"{pad}inverse = 1.0 / length",
        f"{pad}rate = (nx * nvy - ny * nvx) * inverse * inverse",
        f"{pad}stretch = length - leg_length",
        f"{pad}pos_error = max(abs(ex), abs(ey)) * inv_pos_scale",
        f"{pad}vel_error = max(abs(evx), abs(evy)) * inv_vel_scale",
    ]
    for name, value in (
        ("new_x", "nx"), ("new_y", "ny"), ("new_xdot", "nvx"), ("new_ydot", "nvy"),
        ("last_x", f"ax{last}"), ("last_y", f"ay{last}"),
        ("error", "max(pos_error, vel_error)"),
        ("omega", "math.sqrt(k_over_m + 3.0 * rate * rate + gravity * inverse)"),
    ):
        out.append(f"{pad}{cell(name)} = {value}")
    out.append(f"{pad}{cell('specific_energy')} = (0.5 * (nvx * nvx + nvy * nvy) + gravity * ny")
    out.append(f"{pad}                          + 0.5 * k_over_m * stretch * stretch)")
    return out


def source():
    """The text of :mod:`pogo.core.rkn_kernels`."""
    lines = _HEADER.format(lanes=LANES, rows=_rows_text(", ".join(ROWS))).splitlines()
    lines.append(f"LANES = {LANES}")
    lines.append(f"ROWS = {len(ROWS)}")
    lines += [f"ROW_{name.upper()} = {i}" for i, name in enumerate(ROWS)]
    for pair, suffix in _PAIRS:
        flags = 'cache=True, error_model="numpy", fastmath={"contract"}'
        lines += ["", "", f"@njit({flags})", f"def step_one_{suffix}(buffer, column):",
                  f'    """One {pair} step for the lane in ``column``."""']
        lines += _body(pair, "column", 4)
        lines += ["", "", f"@njit({flags})", f"def step_all_{suffix}(buffer):",
                  f'    """One {pair} step for every column."""',
                  f"    for column in range({LANES}):"]
        lines += _body(pair, "column", 8)
    return "\n".join(lines) + "\n"


def _rows_text(rows):
    words = rows.split(" ")
    lines, line = [], ""
    for word in words:
        if len(line) + len(word) + 1 > 88:
            lines.append(line.rstrip())
            line = ""
        line += word + " "
    lines.append(line.rstrip())
    return "\n".join(lines)


PACKAGE = Path(__file__).resolve().parent.parent / "src" / "pogo"


def target():
    """Where the generated module lives."""
    return PACKAGE / "core" / "rkn_kernels.py"


if __name__ == "__main__":
    # Stand-in packages, so that pogo's __init__ files (which import the
    # generated module, perhaps stale) are not run.
    for name, folder in (("pogo", PACKAGE), ("pogo.core", PACKAGE / "core")):
        spec = importlib.util.spec_from_file_location(
            name, folder / "__init__.py", submodule_search_locations=[str(folder)])
        sys.modules[name] = importlib.util.module_from_spec(spec)
    target().write_text(source(), encoding="utf-8")
    print(f"wrote {target()}")
