"""What a robot model must be beyond what MuJoCo's compiler checks, said in one line before anything runs.

- Its size (:func:`check_size`, on the parsed spec, before it is compiled): a model of tens of thousands of
  bodies or geoms overflows MuJoCo's stack in the first step (``mj_stackAlloc: out of memory``).
- MuJoCo's warnings while a model is read held (:func:`held_warnings`): a model refused is one line.
"""

from __future__ import annotations

import contextlib
import threading

import mujoco

#: the most bodies and geoms a robot model may have (the bundled ones: 6 and 8 bodies, 8 geoms each; the terrain's
#: geoms are added after this check). A 1 s walk of 10,000 static geoms took 94 s, of 1,000 colliding bodies 32 s
MAX_BODIES = 100
MAX_GEOMS = 1000


def check_size(spec: mujoco.MjSpec) -> str | None:
    """Why the parsed model is too large to simulate, or None."""
    nb, ng = len(spec.bodies), len(spec.geoms)
    if nb > MAX_BODIES:
        return f"{nb:,} bodies; at most {MAX_BODIES:,} are simulated"
    if ng > MAX_GEOMS:
        return f"{ng:,} geoms; at most {MAX_GEOMS:,} are simulated"
    return None


# --------------------------------------------------------------------------- MuJoCo's warnings while a model is read
_HELD = threading.local()


@contextlib.contextmanager
def held_warnings():
    """Within (this thread): MuJoCo's warnings are kept in the list yielded instead of printed, so that a model
    refused is one line (the warning, if any, said in it) and one accepted can print them after."""
    prev = getattr(_HELD, "warnings", None)
    _HELD.warnings = []
    try:
        yield _HELD.warnings
    finally:
        _HELD.warnings = prev


def hold(message: str) -> bool:
    """Keep MuJoCo's warning ``message`` if :func:`held_warnings` is active in this thread (True), else False."""
    held = getattr(_HELD, "warnings", None)
    if held is None:
        return False
    held.append(message.strip())
    return True


def said(warnings: list[str]) -> str:
    """The first held warning as the end of a one-line refusal ("" without one)."""
    return f" (MuJoCo warned: {warnings[0].splitlines()[0]})" if warnings else ""
