"""mkdocs hook: the README is the site's home page and the changelog one of its pages.

Both files live at the top of the repository, where GitHub and PyPI show them, and name the
pages of ``docs/`` by their path from there (``docs/case_study.md``). The hook adds them to the
site as ``index.md`` and ``changelog.md`` with those links made relative to ``docs/``, so
there is one copy of each text and ``mkdocs build --strict`` checks its links like any page's.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from mkdocs.structure.files import File, Files

# repository file -> its page in the site
PAGES = {"README.md": "index.md", "CHANGELOG.md": "changelog.md"}

_LINK = re.compile(r"\]\((?!https?://|#)([^)\s]+)\)")


def _relink(text: str) -> str:
    """Links of a top-level file, made relative to ``docs/``."""

    def target(match: re.Match[str]) -> str:
        path = match.group(1)
        if path.startswith("docs/"):
            path = path[len("docs/") :]
        else:
            path = PAGES.get(path, path)
        return f"]({path})"

    return _LINK.sub(target, text)


def on_files(files: Files, config: Any) -> Files:
    root = Path(config["config_file_path"]).parent
    for source, page in PAGES.items():
        text = (root / source).read_text(encoding="utf-8")
        files.append(File.generated(config, page, content=_relink(text)))
    return files
