"""What every role process shares: logging set-up, clean stop on SIGINT/SIGTERM, seeds."""

from __future__ import annotations

import argparse
import logging
import signal
import threading
from typing import Any

import numpy as np

__all__ = ["setup_logging", "StopFlag", "rng_for", "add_common_args", "ConfigError"]


class ConfigError(ValueError):
    """A configuration problem that ends a process with exit code 2 and one line."""


def setup_logging(level: str = "INFO", name: str = "") -> None:
    logging.basicConfig(
        level=getattr(logging, level.upper(), logging.INFO),
        format=f"%(asctime)s {name} %(levelname)s %(name)s: %(message)s",
    )


class StopFlag:
    """Set by SIGINT/SIGTERM (or by a stop message); processes poll it and exit cleanly."""

    def __init__(self, install: bool = True) -> None:
        self.event = threading.Event()
        if install and threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGTERM, self._on_signal)
            signal.signal(signal.SIGINT, self._on_signal)

    def _on_signal(self, signum: int, frame: Any) -> None:
        self.event.set()

    def set(self) -> None:
        self.event.set()

    def __bool__(self) -> bool:
        return self.event.is_set()


def rng_for(seed: int, *stream: int) -> np.random.Generator:
    """A generator derived from the run seed and a stream path (role, robot ID, ...).

    >>> float(rng_for(1, 2, 3).random()) == float(rng_for(1, 2, 3).random())
    True
    """
    return np.random.default_rng(np.random.SeedSequence(entropy=seed, spawn_key=tuple(stream)))


ROLE_STREAM = {"world": 1, "coordinator": 2, "agent": 3}


def add_common_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--run", required=True, help="run id (key prefix swarm/<run>)")
    p.add_argument("--log-level", default="INFO", help="logging level (default INFO)")
