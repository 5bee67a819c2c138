"""A test's helper process reports its state through a JSON file: the process rewrites it every
`period_s` (atomically: written beside it, then renamed), the test reads it whenever it likes."""
from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from pathlib import Path


def write_every(path: str, state: Callable[[], dict], running: Callable[[], bool],
                period_s: float = 0.1) -> None:
    """Writes `state()` to `path` every `period_s` while `running()`."""
    while running():
        with open(path + ".tmp", "w") as f:
            json.dump(state(), f)
        os.replace(path + ".tmp", path)
        time.sleep(period_s)


def read(path: Path) -> dict | None:
    """The last state written, None before the first."""
    try:
        return json.loads(path.read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return None
