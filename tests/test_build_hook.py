"""The build hook's message when npm is missing: said first, alone, without a traceback."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType, SimpleNamespace

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _hook_module(monkeypatch: pytest.MonkeyPatch):  # type: ignore[no-untyped-def]
    # hatchling is there only while pip builds the package: a stand-in for its base class.
    try:
        import hatchling.builders.hooks.plugin.interface  # noqa: F401
    except ImportError:
        names = ["hatchling", "hatchling.builders", "hatchling.builders.hooks",
                 "hatchling.builders.hooks.plugin", "hatchling.builders.hooks.plugin.interface"]
        for name in names:
            monkeypatch.setitem(sys.modules, name, ModuleType(name))
        sys.modules[names[-1]].BuildHookInterface = object  # type: ignore[attr-defined]
    spec = importlib.util.spec_from_file_location("fosssim_hatch_build", ROOT / "hatch_build.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_without_npm_the_build_says_so_first_and_exits(monkeypatch: pytest.MonkeyPatch,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    hook = _hook_module(monkeypatch)
    monkeypatch.delenv("FOSSSIM_SKIP_WEB_BUILD", raising=False)
    monkeypatch.setattr(hook.shutil, "which", lambda name: None)
    fake = SimpleNamespace(root=str(ROOT), target_name="wheel")
    with pytest.raises(SystemExit) as info:
        hook.CustomBuildHook.initialize(fake, "editable", {"force_include": {}})  # type: ignore[arg-type]
    assert info.value.code == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("fosssim build: error: building fosssim needs npm"), err
    assert "FOSSSIM_SKIP_WEB_BUILD=1" in err and "Traceback" not in err
    assert sys.exc_info() == (None, None, None)
