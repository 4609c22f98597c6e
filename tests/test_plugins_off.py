"""pydantic's plugin loader skipped while plugins are off: the same plugins seen, without importlib.metadata.

Each case runs in a fresh interpreter, since which modules were imported
before is the whole question. The plugin cases install a real pydantic
plugin through an entry point of a distribution written into a temporary
folder on ``sys.path``, which is how pydantic finds plugins.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_PLUGIN = '''
SEEN = []


class Plugin:
    def new_schema_validator(self, schema, schema_type, schema_type_path, schema_kind, config, plugin_settings):
        SEEN.append(schema_type.__name__)
        return None, None, None


plugin = Plugin()
'''

# builds and uses one model, after the lean loader (``lean``) or not; prints what the plugin saw
_CASE = """
import json, sys
lean = sys.argv[1] == "lean"
from graspcli import plugins_off
installed = plugins_off.install() if lean else None
import pydantic
class Spec(pydantic.BaseModel):
    name: str = ""
value = Spec.model_validate({"name": "x"}).name
import probe_plugin
print(json.dumps({"installed": installed, "value": value, "seen": probe_plugin.SEEN,
                  "metadata": "importlib.metadata" in sys.modules}))
"""


def _plugin_folder(tmp_path: Path) -> Path:
    tmp_path.mkdir()
    (tmp_path / "probe_plugin.py").write_text(_PLUGIN)
    info = tmp_path / "probe_plugin-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: probe-plugin\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[pydantic]\nprobe = probe_plugin:plugin\n")
    return tmp_path


def _run(code: str, *args: str, cwd: Path, disable: str | None, path: Path | None = None) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "PYDANTIC_DISABLE_PLUGINS"}
    env["PYTHONPATH"] = os.pathsep.join(str(p) for p in (ROOT, path) if p is not None)
    if disable is not None:
        env["PYDANTIC_DISABLE_PLUGINS"] = disable
    r = subprocess.run([sys.executable, "-c", code, *args], cwd=cwd, env=env, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_with_plugins_off_no_plugin_runs_and_importlib_metadata_is_not_imported(tmp_path):
    folder = _plugin_folder(tmp_path / "site")
    for value in ("__all__", "1", "true"):
        got = _run(_CASE, "lean", cwd=tmp_path, disable=value, path=folder)
        assert got == {"installed": True, "value": "x", "seen": [], "metadata": False}, value
    # pydantic's own loader: the same plugins (none), after importing importlib.metadata
    assert _run(_CASE, "own", cwd=tmp_path, disable="__all__", path=folder) == {
        "installed": None, "value": "x", "seen": [], "metadata": True}


def test_with_plugins_on_the_real_loader_finds_the_same_plugins(tmp_path):
    folder = _plugin_folder(tmp_path / "site")
    for disable in (None, "another_plugin"):  # unset, or only another plugin turned off
        own = _run(_CASE, "own", cwd=tmp_path, disable=disable, path=folder)
        lean = _run(_CASE, "lean", cwd=tmp_path, disable=disable, path=folder)
        assert own["seen"] == ["Spec"], own  # the probe plugin works at all
        assert lean == {**own, "installed": True}
    # a plugin turned off by its name stays off through the lean loader too
    assert _run(_CASE, "lean", cwd=tmp_path, disable="probe", path=folder)["seen"] == []


def test_the_loaders_other_names_are_pydantics_and_a_second_install_does_nothing(tmp_path):
    got = _run("""
import json, sys
from graspcli import plugins_off
first, second = plugins_off.install(), plugins_off.install()
from pydantic.plugin._loader import PYDANTIC_ENTRY_POINT_GROUP
real = sys.modules[plugins_off.MODULE]
import pydantic.plugin
print(json.dumps({"first": first, "second": second, "group": PYDANTIC_ENTRY_POINT_GROUP,
                  "replaced": real.get_plugins is not plugins_off.get_plugins,
                  "bound": pydantic.plugin._loader is real, "again": plugins_off.install()}))
""", cwd=tmp_path, disable="__all__")
    assert got == {"first": True, "second": False, "group": "pydantic", "replaced": True, "bound": True,
                   "again": False}
