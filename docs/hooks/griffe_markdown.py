"""Griffe extension: the package's docstrings as Markdown for mkdocstrings.

Griffe reads the package statically, the compiled core from its stubs (``_core.pyi``, held to
the module by ``mypy.stubtest``): they give every signature with its types. The docstrings of
the core are taken from the built module when it imports, since they are what ``help()``
shows; the stub's docstring stands in for an object the module does not document, or when no
build is importable (then the site shows the stubs alone).

The docstrings are written for ``help()`` and numpydoc: units in brackets (``times[k] [s]``)
and Sphinx roles (``:func:`fly```). Markdown reads ``[k] [s]`` as a reference link to an
undefined label, which a strict build rejects and a lenient one renders wrongly, and it shows
``:func:`` literally. This extension escapes the second bracket of such a pair and turns a
role into inline code, outside code spans, code blocks and doctest lines; nothing else of the
text changes.
"""

from __future__ import annotations

import importlib
import inspect
import re
from typing import Any

import griffe

_CORE = "it2fpid._core"

_ROLE = re.compile(r":(?:py:)?(?:func|class|meth|mod|data|attr|exc|obj|const):`~?([^`]+)`")
_PAIR = re.compile(r"\](\s?)\[")
_CODE_SPAN = re.compile(r"(`+)(?:.+?)\1", re.S)


def _prose(text: str) -> str:
    """Rewrite one stretch of prose that holds no code span."""
    return _PAIR.sub(lambda m: "]" + m.group(1) + "\\[", text)


def _line(line: str) -> str:
    """Rewrite one line outside a code block, keeping its code spans as they are."""
    line = _ROLE.sub(lambda m: "`" + m.group(1) + "`", line)
    out, last = [], 0
    for m in _CODE_SPAN.finditer(line):
        out.append(_prose(line[last : m.start()]))
        out.append(m.group(0))
        last = m.end()
    out.append(_prose(line[last:]))
    return "".join(out)


def to_markdown(text: str) -> str:
    """The docstring ``text`` with bracket pairs escaped and roles as inline code."""
    lines, fenced = [], False
    for line in text.split("\n"):
        stripped = line.lstrip()
        if stripped.startswith("```"):
            fenced = not fenced
            lines.append(line)
        elif fenced or stripped.startswith((">>>", "... ")) or stripped == "...":
            lines.append(line)
        else:
            lines.append(_line(line))
    return "\n".join(lines)


def _runtime_doc(path: str) -> str | None:
    """The ``__doc__`` of the built object at the dotted ``path`` under the core, if any."""
    try:
        target: Any = importlib.import_module(_CORE)
    except ImportError:
        return None
    for name in path[len(_CORE) + 1 :].split(".") if path != _CORE else []:
        target = getattr(target, name, None)
        if target is None:
            return None
    doc = getattr(target, "__doc__", None)
    if not isinstance(doc, str) or not doc.strip():
        return None
    # a constant's __doc__ is its type's (list, dict, float): the stub documents it
    if doc == getattr(type(target), "__doc__", None):
        return None
    return doc


class MarkdownDocstrings(griffe.Extension):
    """Takes the core's docstrings from the build and rewrites every docstring as Markdown.

    A function that the stubs declare only by its ``@overload`` variants (``reproduce``: its
    return type depends on ``return_flights``) has no implementation in the stubs for griffe to
    document; it becomes a member whose signature is its first variant's, with every variant
    listed.
    """

    def _document(self, obj: Any) -> None:
        path = obj.path
        if path.startswith(_CORE + "."):
            doc = _runtime_doc(path)
            if doc is not None:
                text = inspect.cleandoc(doc)
                if obj.docstring is None:
                    obj.docstring = griffe.Docstring(text, parent=obj)
                else:
                    obj.docstring.value = text
        if obj.docstring is not None:
            obj.docstring.value = to_markdown(obj.docstring.value)

    @staticmethod
    def _constructor(obj: Any) -> None:
        """A compiled class is built by ``__new__`` (the stubs say so); mkdocstrings shows a
        class's signature from ``__init__``, so the class gets one with the same parameters."""
        if obj.kind is not griffe.Kind.CLASS or "__init__" in obj.members:
            return
        new = obj.members.get("__new__")
        if new is None or new.is_alias or not new.parameters:
            return
        params = list(new.parameters)[1:]  # without cls
        init = griffe.Function(
            "__init__",
            lineno=new.lineno,
            endlineno=new.endlineno,
            parameters=griffe.Parameters(*params),
            returns="None",
        )
        obj.set_member("__init__", init)

    def on_instance(self, *, obj: Any, **kwargs: Any) -> None:
        self._document(obj)

    def on_members(self, *, obj: Any, **kwargs: Any) -> None:
        self._constructor(obj)
        overloads = getattr(obj, "overloads", None)
        if not isinstance(overloads, dict):
            return
        for name, variants in list(overloads.items()):
            if not variants or name in obj.members:
                continue
            first = variants[0]
            func = griffe.Function(
                name,
                lineno=first.lineno,
                endlineno=variants[-1].endlineno,
                parameters=first.parameters,
                returns=first.returns,
                docstring=first.docstring,
            )
            func.overloads = variants
            obj.set_member(name, func)
            self._document(func)
