"""The folder of scenes ``fosssim serve FOLDER`` works on: listing, reading, atomic saving.

It holds scenes (``.xml``, ``.json``) and the user's code (``.py`` modules, which the
server only reads and writes as text: it never imports them).

Scene names are paths relative to the folder, with ``/`` between parts
(``springs/two.xml``). A name that is absolute, climbs out with ``..``, names
a hidden file, or resolves (through a link) outside the folder is refused, so
no request can read or write anything else on the machine.
"""

from __future__ import annotations

import hashlib
import html
import json
import os
import re
from pathlib import Path
from typing import TYPE_CHECKING

from fosssim.io import load_scene, save_scene
from fosssim.scene import Problem, Scene, SceneError

if TYPE_CHECKING:
    from fosssim.catalogue import Catalogue

__all__ = ["Workspace", "WorkspaceError", "SCENE_SUFFIXES", "CODE_SUFFIXES"]

SCENE_SUFFIXES = (".xml", ".json")
CODE_SUFFIXES = (".py",)
_MAX_LISTED = 5000
# The usual limits of Linux file systems: a part of a path (NAME_MAX), and a whole name
# far inside PATH_MAX once the folder's own path is put in front of it.
MAX_PART = 255
MAX_NAME = 1024
_SKIP_DIRS = {"node_modules", "__pycache__"}


class WorkspaceError(ValueError):
    """A request about the workspace that cannot be met; ``status`` is the HTTP status."""

    def __init__(self, message: str, status: int = 400):
        super().__init__(message)
        self.status = status


# Where a scene's description is looked for: the start of its file.
_DESCRIPTION_BYTES = 65536
_XML_DESCRIPTION = re.compile(r"""<description\s[^>]*?\btext\s*=\s*(["'])(.*?)\1""", re.S)
_JSON_DESCRIPTION = re.compile(r'"description"\s*:\s*"((?:[^"\\]|\\.)*)"')


class Workspace:
    def __init__(self, root: str | Path):
        root = Path(root)
        if not root.is_dir():
            raise WorkspaceError(f"no such folder: {root}", 404)
        self.root = root.resolve()

    def names(self, suffixes: tuple[str, ...] = SCENE_SUFFIXES) -> list[str]:
        """The scene files (or others, by ``suffixes``) under the folder, hidden ones left out."""
        out: list[str] = []
        for dirpath, dirnames, filenames in os.walk(self.root):
            dirnames[:] = sorted(d for d in dirnames
                                 if not d.startswith(".") and d not in _SKIP_DIRS)
            rel = Path(dirpath).relative_to(self.root)
            for f in sorted(filenames):
                if not f.startswith(".") and f.lower().endswith(suffixes):
                    out.append((rel / f).as_posix())
                    if len(out) >= _MAX_LISTED:
                        return out
        return out

    def path(self, name: str, suffixes: tuple[str, ...] = SCENE_SUFFIXES) -> Path:
        """The file called ``name``; WorkspaceError if the name is not a safe file name."""
        what = "scene" if suffixes == SCENE_SUFFIXES else "code file"
        example = "folder/scene.xml" if suffixes == SCENE_SUFFIXES else "folder/forces.py"
        if not name or "\\" in name or "\0" in name or name.startswith("/"):
            raise WorkspaceError(f"'{name}' is not a {what} name: expected a relative path "
                                 f"like '{example}'")
        if len(name) > MAX_NAME:
            raise WorkspaceError(f"'{name[:40]}...' is not a {what} name: it has {len(name)} "
                                 f"characters; at most {MAX_NAME} are allowed")
        parts = name.split("/")
        long = next((p for p in parts if len(p.encode("utf-8", "surrogatepass")) > MAX_PART), None)
        if long is not None:
            raise WorkspaceError(f"'{long[:40]}...' is not a {what} name: a file or folder name "
                                 f"is at most {MAX_PART} bytes (UTF-8) long")
        if any(p in ("", ".", "..") or p.startswith(".") for p in parts):
            raise WorkspaceError(f"'{name}' is not a {what} name: no empty, '.', '..' or hidden "
                                 "parts are allowed")
        if not name.lower().endswith(suffixes):
            raise WorkspaceError(f"'{name}' is not a {what} name: it must end in "
                                 + " or ".join(suffixes))
        p = self.root.joinpath(*parts)
        try:
            resolved = p.resolve()
        except (OSError, RuntimeError) as exc:  # a loop of links, a name the system refuses
            raise WorkspaceError(f"'{name}' cannot be used as a {what} name: "
                                 f"{getattr(exc, 'strerror', None) or exc}") from None
        if self.root not in resolved.parents:
            raise WorkspaceError(f"'{name}' is outside the workspace folder")
        return p

    def version(self, name: str) -> str | None:
        """What the file holds now, as a short hash of its bytes; None if there is none."""
        try:
            return hashlib.sha256(self.path(name).read_bytes()).hexdigest()[:32]
        except OSError:
            return None

    def description(self, name: str) -> str:
        """The scene's ``description`` as its file states it, read from the file's first
        bytes (the gallery lists every file: none is parsed whole); "" when there is none."""
        try:
            with open(self.path(name), "rb") as f:
                head = f.read(_DESCRIPTION_BYTES).decode("utf-8", errors="replace")
        except (OSError, WorkspaceError):
            return ""
        if name.lower().endswith(".json"):
            m = _JSON_DESCRIPTION.search(head)
            if m:
                try:
                    return str(json.loads(f'"{m.group(1)}"'))
                except ValueError:
                    return ""
            return ""
        m = _XML_DESCRIPTION.search(head)
        return html.unescape(m.group(2)) if m else ""

    def load(self, name: str, catalogue: Catalogue | None = None) -> Scene:
        p = self.path(name)
        if not p.is_file():
            raise WorkspaceError(f"no scene '{name}' in the workspace", 404)
        return load_scene(p, catalogue=catalogue)

    def read_code(self, name: str) -> str:
        p = self.path(name, CODE_SUFFIXES)
        if not p.is_file():
            raise WorkspaceError(f"no code file '{name}' in the workspace", 404)
        try:
            return p.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            raise WorkspaceError(f"'{name}' is not UTF-8 text", 422) from None
        except OSError as exc:
            raise WorkspaceError(f"cannot read '{name}': {exc.strerror or exc}", 500) from None

    def save_code(self, name: str, source: str, *, overwrite: bool = True) -> None:
        """Write a code file atomically, with the same rules as :meth:`save`."""
        from fosssim.io.files import write_atomic
        p = self.path(name, CODE_SUFFIXES)
        self._may_write(name, p, overwrite)
        try:
            write_atomic(p, source.encode("utf-8"))
        except OSError as exc:
            raise WorkspaceError(f"cannot write '{name}': {exc.strerror or exc}", 500) from None

    @staticmethod
    def _update_xml(p: Path, scene: Scene, catalogue: Catalogue | None) -> None:
        from fosssim.io.files import write_atomic
        from fosssim.io.xml import update_xml
        try:
            old = p.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            old = p.read_bytes().decode("latin-1")
        new = update_xml(old, scene, catalogue)
        if new != old:
            write_atomic(p, new.encode("utf-8"))

    def _may_write(self, name: str, p: Path, overwrite: bool) -> None:
        if not p.parent.is_dir():
            raise WorkspaceError(f"cannot save '{name}': the folder '{p.parent.relative_to(self.root)}' "
                                 "does not exist in the workspace", 404)
        if p.exists():
            if not overwrite:
                raise WorkspaceError(f"'{name}' exists already in the workspace; it was kept "
                                     "(save again to replace it)", 412)
            if not p.is_file():
                raise WorkspaceError(f"cannot save '{name}': it is a folder", 409)
            # No write bit at all counts as read-only even for root, whom os.access lets write.
            if not os.access(p, os.W_OK) or p.stat().st_mode & 0o222 == 0:
                raise WorkspaceError(f"cannot save '{name}': the file is read-only; it was kept", 403)

    def save(self, name: str, scene: Scene, *, overwrite: bool = True,
             base_version: str | None = None, catalogue: Catalogue | None = None) -> None:
        """Write ``scene`` to ``name`` (format by its suffix) via a temporary file and rename.

        An existing file is replaced only with ``overwrite`` (else WorkspaceError, status
        412), only when it is writable (else status 403): its permissions are kept, and
        with ``base_version`` only if it still holds that version (else status 409: it
        changed on disk since it was opened). An XML file keeps its comments and the text
        of every element the new scene did not change.
        """
        p = self.path(name)
        self._may_write(name, p, overwrite)
        if base_version is not None and p.exists() and self.version(name) != base_version:
            raise WorkspaceError(f"'{name}' has changed on disk since it was opened; it was "
                                 "kept (save again to replace it)", 409)
        try:
            if p.suffix.lower() == ".xml" and p.is_file():
                self._update_xml(p, scene, catalogue)
            else:
                save_scene(scene, p)
        except OSError as exc:
            raise SceneError(Problem("scene", None, None,
                                     f"cannot write '{name}': {exc.strerror or exc}")) from None
