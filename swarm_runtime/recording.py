"""rerun recordings: one ``.rrd`` per process, one recording id per run (DESIGN §10).

Every process of a run logs with the same application and recording id, so
``rerun runs/<run>/*.rrd`` opens one merged recording. A process writes to
``<role>[-<id>].rrd.part`` and renames it to ``.rrd`` when it closes cleanly, so a crash
never leaves a half file under the final name. ``connect`` streams to a live viewer
instead (``rerun --serve`` / the viewer's gRPC URL). Time is the simulated ``tick`` and
``sim_time`` timelines, never wall time.
"""

from __future__ import annotations

import logging
import os
import subprocess
from pathlib import Path
from typing import Any

__all__ = ["Recorder", "APP_ID", "disable_analytics"]

log = logging.getLogger(__name__)
APP_ID = "swarm_emulator"


def disable_analytics() -> None:
    """Switch off the rerun viewer's usage analytics for this user (idempotent, quiet)."""
    try:
        subprocess.run(["rerun", "analytics", "disable"], capture_output=True, timeout=20, check=False)
    except (OSError, subprocess.SubprocessError):  # pragma: no cover - rerun CLI missing
        pass


class Recorder:
    """A rerun recording stream of one process, or a no-op when disabled.

    Parameters
    ----------
    run_id : str
        Used as the rerun recording id (shared by every process of the run).
    name : str
        File stem, e.g. ``world`` or ``agent-7``.
    out_dir : Path or None
        Folder for ``<name>.rrd``; None with ``connect`` None disables recording.
    connect : str or None
        gRPC URL of a live viewer (``rerun+http://127.0.0.1:9876/proxy``).
    """

    def __init__(self, run_id: str, name: str, out_dir: Path | None, connect: str | None = None) -> None:
        self.enabled = out_dir is not None or bool(connect)
        self.rec: Any = None
        self._part: Path | None = None
        self._final: Path | None = None
        if not self.enabled:
            return
        import rerun as rr

        self.rr = rr
        self.rec = rr.RecordingStream(APP_ID, recording_id=run_id, send_properties=False)
        if connect:
            self.rec.connect_grpc(connect)
        else:
            assert out_dir is not None
            out_dir.mkdir(parents=True, exist_ok=True)
            self._final = out_dir / f"{name}.rrd"
            self._part = out_dir / f"{name}.rrd.part"
            self.rec.save(str(self._part))

    def set_time(self, tick: int, sim_time: float) -> None:
        if self.rec is not None:
            self.rec.set_time("tick", sequence=int(tick))
            self.rec.set_time("sim_time", duration=float(sim_time))

    def log(self, path: str, entity: Any, *, static: bool = False) -> None:
        if self.rec is not None:
            self.rec.log(path, entity, static=static)

    def scalar(self, path: str, value: float) -> None:
        if self.rec is not None:
            self.rec.log(path, self.rr.Scalars(float(value)))

    def close(self) -> None:
        """Flush, close the file and move it to its final name."""
        if self.rec is None:
            return
        rec, self.rec = self.rec, None
        try:
            rec.flush(timeout_sec=10.0)
            rec.disconnect()
        except Exception:  # pragma: no cover
            log.exception("closing the recording failed")
            return
        if self._part is not None and self._final is not None and self._part.exists():
            os.replace(self._part, self._final)
