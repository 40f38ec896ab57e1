"""JupyterLab on the book's chapters: the server side of `make lab`.

tools/lab.sh (which `make lab` and tests/lab run) puts this directory on JUPYTER_CONFIG_PATH, so
this file is loaded on top of the user's own Jupyter configuration. Beside it,
settings/overrides.json holds the JupyterLab settings overrides (a chapter opens as a notebook
on double-click, no news notifications).

* the server serves the working copy of the chapters (``notebooks/``, which tools/lab.sh has
  just brought up to date from the book; ``WORLDMODEL_NOTEBOOKS`` names another), starts in
  its book/, opens no browser and prints the URL with its token; as root (containers, many
  cloud machines) it runs instead of refusing to;
* no request leaves the machine: no news feed, no update check;
* chapters open unmodified: see :class:`ChapterContentsManager`.

The book's own sources (book/*.md, exercises/*.md) are not served: a student's edits and
JupyterLab's autosave go to the working copy (see tools/lab_notebooks.py).
"""

import asyncio
import json
import os
import pathlib
import sys

from jupytext import AsyncTextFileContentsManager

ROOT = pathlib.Path(__file__).resolve().parents[1]

# the kernel's language_info, as ipykernel reports it in its kernel_info reply
_LANGUAGE_INFO = (
    "import json; from ipykernel.ipkernel import IPythonKernel; "
    "print(json.dumps(IPythonKernel.language_info))"
)


class ChapterContentsManager(AsyncTextFileContentsManager):
    """Jupytext's contents manager, serving a notebook with its kernel's ``language_info``.

    The working copy's notebooks (and a text notebook, such as a chapter's MyST Markdown) carry
    no ``language_info``: it depends on the machine (the Python version). JupyterLab 4 marks
    a notebook modified as soon as it adds that entry -- first a placeholder (``NotebookModel``
    fills in ``{"name": ""}`` when it serializes the notebook), then the kernel's own when the
    kernel is ready -- so every chapter opened "modified" and autosave rewrote it. Served with
    the kernel's ``language_info`` already in place, nothing changes on open; on save Jupytext
    drops it again (its default metadata filter for text notebooks), so the file stays as it is.
    The kernelspec in the chapters' headers is the one ``make install`` registers, so the
    kernel's start changes nothing either.
    """

    _language_infos: dict = {}

    async def get(self, path, content=True, type=None, format=None, **kwargs):  # noqa: A002
        model = await super().get(path, content=content, type=type, format=format, **kwargs)
        if content and model.get("type") == "notebook":
            metadata = model["content"]["metadata"]
            name = metadata.get("kernelspec", {}).get("name")
            if name and "language_info" not in metadata:
                info = await self._language_info(name)
                if info:
                    metadata["language_info"] = info
        return model

    async def _language_info(self, name):
        if name not in self._language_infos:
            self._language_infos[name] = await self._ask_kernel_python(name)
        return self._language_infos[name]

    async def _ask_kernel_python(self, name):
        """The ``language_info`` of an ipykernel kernelspec, from its own interpreter."""
        try:
            spec = self.parent.kernel_spec_manager.get_kernel_spec(name)
        except Exception:  # noqa: BLE001 - no such kernel: Lab asks for one, nothing to add
            return None
        argv = list(spec.argv)
        if spec.language != "python" or "ipykernel_launcher" not in argv:
            return None
        python = argv[0]
        if python in {"python", f"python{sys.version_info[0]}",
                      "python%i.%i" % sys.version_info[:2]}:
            python = sys.executable  # as jupyter_client launches it
        try:
            proc = await asyncio.create_subprocess_exec(
                python, "-c", _LANGUAGE_INFO,
                stdout=asyncio.subprocess.PIPE, stderr=asyncio.subprocess.DEVNULL)
            out, _ = await asyncio.wait_for(proc.communicate(), timeout=60)
            info = json.loads(out) if proc.returncode == 0 else None
        except (OSError, ValueError, asyncio.TimeoutError) as err:
            self.log.warning("worldmodel: no language_info for kernel %s: %s", name, err)
            return None
        self.log.info("worldmodel: text notebooks of kernel %s open with language_info %s",
                      name, info)
        return info


c = get_config()  # noqa: F821 - provided by traitlets when it loads this file

c.ServerApp.contents_manager_class = ChapterContentsManager
c.ServerApp.root_dir = os.environ.get("WORLDMODEL_NOTEBOOKS", str(ROOT / "notebooks"))
c.ServerApp.open_browser = False
c.ServerApp.allow_root = os.geteuid() == 0
c.LabApp.default_url = "/lab/tree/book"
c.LabApp.app_settings_dir = str(ROOT / "lab" / "settings")
c.LabApp.news_url = None
c.LabApp.check_for_updates_class = "jupyterlab.handlers.announcements.NeverCheckForUpdate"
