"""`biped view RUN_OR_RRD`: open a walk's recording (walk.rrd) in rerun's viewer.

RUN_OR_RRD is a .rrd file, a walk folder (its walk.rrd) or a results folder (its walk_K0.5, else the first
walk in it). The viewer is rerun's own program (shipped with rerun-sdk); it needs a display, or
``--web`` serves it to a browser on this machine.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import Annotated

import typer

from bipedcli.cli.common import Echo, app, user_errors
from bipedcli.infra.errors import BipedError


def recording_of(path: Path) -> Path:
    """The .rrd a path stands for: itself, its folder's walk.rrd, or a results folder's main walk's."""
    from bipedcli.infra.files import check_input

    path = Path(path)
    if path.is_dir():
        candidates = [path / "walk.rrd", path / "walk_K0.5" / "walk.rrd", *sorted(path.glob("*/walk.rrd"))]
        found = next((c for c in candidates if c.is_file()), None)
        if found is None:
            raise BipedError(f"{path} holds no walk.rrd (a walk folder of biped walk or biped reproduce)")
        path = found
    elif path.suffix != ".rrd":
        raise BipedError(f"{path} is not a .rrd recording (biped walk writes walk.rrd)")
    check_input(path, "recording")
    if not is_recording(path):
        raise BipedError(f"{path} is not a rerun recording (no rerun file header; biped walk writes walk.rrd)")
    return path


def is_recording(path: Path) -> bool:
    """Whether ``path`` starts as a rerun recording does (``RRF`` and a format digit: RRF2 for rerun 0.47)."""
    from bipedcli.infra.files import open_regular

    try:
        with open_regular(path) as fh:
            head = fh.read(4)
    except OSError:
        return False
    return len(head) == 4 and head[:3] == b"RRF" and head[3:].isdigit()


def viewer_command(rrd: Path, web: bool) -> list[str]:
    """rerun's viewer on ``rrd`` (in a browser with ``web``)."""
    try:
        import rerun_cli
    except ImportError:
        raise BipedError("rerun's viewer is not installed (pip install rerun-sdk)") from None
    exe = Path(rerun_cli.__file__).with_name("rerun")
    cmd = [str(exe)] if exe.is_file() else [sys.executable, "-m", "rerun_cli"]
    return cmd + [str(rrd)] + (["--web-viewer"] if web else [])


@app.command()
@user_errors
def view(
    run: Annotated[Path, typer.Argument(metavar="RUN_OR_RRD", help="A walk.rrd, a walk folder or a results "
                                        "folder (its walk_K0.5).")],
    web: Annotated[bool, typer.Option("--web", help="Serve the viewer to a browser on this machine instead of a "
                                      "window (for a machine without a display).")] = False,
    dry_run: Annotated[bool, typer.Option("--dry-run", help="Print the viewer's command instead of running it.")]
    = False,
) -> None:
    """Open a walk's recording in rerun's viewer: the robot in 3-D beside its joint angles, torques, phases and
    heel strikes over time (the layout stored in walk.rrd)."""
    rrd = recording_of(run)
    cmd = viewer_command(rrd, web)
    if dry_run:
        Echo()(" ".join(cmd))
        return
    if not web and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise BipedError(f"no display for a viewer window: `biped view --web {run}` serves it to a browser, or "
                         f"copy {rrd} to a machine with rerun")
    code = subprocess.call(cmd)
    if code:
        raise typer.Exit(code)
