"""Open a run's recording in the Rerun viewer (``shopfloor view RUN``)."""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from shopfloor.recording.recorder import RRD_FILE


def run_recordings(run_dir_or_rrd: str | Path) -> list[Path]:
    """The ``.rrd`` files of a run: the file itself, or every ``*.rrd`` of the run directory
    (``run.rrd`` first; other parts of the same run share its recording id)."""
    p = Path(run_dir_or_rrd)
    if p.is_file():
        return [p]
    if p.is_dir():
        files = sorted(p.glob("*.rrd"), key=lambda f: (f.name != RRD_FILE, f.name))
        if files:
            return files
        raise FileNotFoundError(f"no recording (*.rrd) in {p}")
    raise FileNotFoundError(f"no such run directory or recording: {p}")


def viewer_executable() -> str | None:
    """The ``rerun`` viewer next to this Python (the rerun-sdk wheel ships it) or on PATH."""
    local = Path(sys.executable).with_name("rerun")
    if local.is_file() and os.access(local, os.X_OK):
        return str(local)
    return shutil.which("rerun")


def has_display() -> bool:
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _shown(p: Path) -> str:
    try:
        rel = p.resolve().relative_to(Path.cwd().resolve())
        return shlex.quote(str(rel))
    except ValueError:
        return shlex.quote(str(p))


def view_run(run_dir_or_rrd: str | Path, *, open_viewer: bool = True) -> str:
    """Open the run's recording in the Rerun viewer where there is a display and a viewer;
    otherwise (or with ``open_viewer=False``) say how to open it. Returns the message."""
    files = run_recordings(run_dir_or_rrd)
    args = " ".join(_shown(f) for f in files)
    exe = viewer_executable()
    if open_viewer and exe and has_display():
        subprocess.Popen(
            [exe, *map(str, files)],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        return f"Opened {args} in the Rerun viewer."
    why = (
        "no display here (DISPLAY / WAYLAND_DISPLAY unset)"
        if not has_display()
        else "the Rerun viewer (`rerun`) is not installed"
        if not exe
        else "not opened"
    )
    return f"Recording: {args} ({why}).\nOpen it with:  rerun {args}\nor in a browser:  rerun --web-viewer {args}"
