"""The CLI builds its spec validators without pydantic's plugin search (a scan of every installed distribution)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

_PROBE = """
import importlib.metadata, json, os, sys
scans = []
real = importlib.metadata.distributions
importlib.metadata.distributions = lambda *a, **k: scans.append(1) or real(*a, **k)
sys.argv = ["graspcli", "validate", "-q", sys.argv[1]]
from graspcli.cli.app import main
try:
    main()
except SystemExit as exc:
    code = exc.code
print(json.dumps({"code": code, "scans": len(scans), "env": os.environ.get("PYDANTIC_DISABLE_PLUGINS")}))
"""


def _probe(env_value: str | None) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "PYDANTIC_DISABLE_PLUGINS"}
    if env_value is not None:
        env["PYDANTIC_DISABLE_PLUGINS"] = env_value
    out = subprocess.run([sys.executable, "-c", _PROBE, str(ROOT / "specs" / "cube-four-point.yaml")],
                         capture_output=True, text=True, env=env, cwd=ROOT, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_validate_never_scans_for_plugins():
    got = _probe(None)
    assert got == {"code": 0, "scans": 0, "env": "__all__"}


def test_a_value_the_user_set_is_kept():
    # a name that matches no installed plugin: pydantic then scans, and the user's choice stands
    got = _probe("no-such-plugin")
    assert got["code"] == 0 and got["env"] == "no-such-plugin" and got["scans"] >= 1
