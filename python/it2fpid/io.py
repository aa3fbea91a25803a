"""Save and load: the classes as plain dicts and as versioned JSON files.

* ``obj.to_dict()`` - a dict of plain JSON types (float, int, None, list, dict) holding the
  constructor arguments, by their parameter names, and the memory of the object (the integral
  and the derivative filter of a controller, the state and time of a vehicle), for
  :class:`FuzzySystem`, :class:`FuzzyPID`, :class:`PID`, :class:`Tricopter`,
  :class:`VelocityController`, :class:`VelocitySteps` and :class:`Waypoint`.
* ``Class.from_dict(d)`` - the object back, continuing bit-identically (also in another
  process: floats are written by ``repr`` and read back exactly).
* :func:`save` and :func:`load` - a file ``{"schema": "it2fpid", "version": 1, "type":
  "FuzzyPID", "data": obj.to_dict()}``, written atomically; also for the general systems
  ``it2fpid.fls.TSK`` and ``it2fpid.fls.Mamdani`` (types ``"fls.TSK"``, ``"fls.Mamdani"``:
  their sets by constructor and arguments, an infinite corner as ``"inf"``, their rules as
  text; :func:`it2fpid.fls.to_plain`), which load back to the same outputs, bit for bit.

There is one description of each object's state: the pickle protocol of the compiled class
(``__getnewargs_ex__`` / ``__getnewargs__`` for the constructor arguments, ``__getstate__`` /
``__setstate__`` for the memory). ``to_dict`` only names those values, after the constructor's
parameters and the entries of ``__getstate__`` (:data:`_CLASSES`; a test holds the names to
the constructors' signatures); ``from_dict`` calls the constructor and ``__setstate__``, so the
core validates every value.

Errors: a ``data`` or an object of the wrong Python type is a ``TypeError``; anything wrong
inside a dict or a file - a missing, unknown, ill-typed or invalid field, another schema, a
newer version, an unknown type - is a ``ValueError`` naming the field (or the file entry).
A path that cannot be read or written raises the ``OSError`` as it comes.
"""

from __future__ import annotations

import json
import os
import pathlib
import secrets
import stat
from typing import TYPE_CHECKING, Any, Callable, Union

import numpy as np

from ._core import (
    PID,
    FuzzyPID,
    FuzzySystem,
    Tricopter,
    VelocityController,
    VelocitySteps,
    Waypoint,
)

if TYPE_CHECKING:
    from .fls import TSK, Mamdani

__all__ = ["SCHEMA", "VERSION", "load", "save"]

SCHEMA = "it2fpid"
"""The ``schema`` entry of every file."""
VERSION = 1
"""The file version written; :func:`load` reads this version and older ones."""

# the classes, by the name of the file's "type" entry, with the names of their constructor
# parameters in order ("**name": the keyword arguments, kept as one dict) and of the entries
# of their __getstate__ tuple (none: no memory beyond the constructor arguments). Named here,
# not read with inspect.signature: a class of an abi3 module has no signature on Python 3.9.
_CLASSES: dict[str, tuple[type, tuple[str, ...], tuple[str, ...]]] = {
    "FuzzySystem": (FuzzySystem, ("rules", "alpha1", "alpha2", "cores1", "cores2"), ()),
    "FuzzyPID": (
        FuzzyPID,
        (
            "alpha1",
            "alpha2",
            "kp",
            "kd",
            "ka",
            "kb",
            "integral_limit",
            "derivative_filter",
            "system",
        ),
        ("integral", "rate"),
    ),
    "PID": (PID, ("kp", "ki", "kd", "integral_limit", "derivative_filter"), ("integral", "rate")),
    "Tricopter": (Tricopter, ("**params",), ("state", "time")),
    "VelocityController": (VelocityController, ("vehicle", "**gains"), ("velocity_integral",)),
    "VelocitySteps": (VelocitySteps, ("times", "velocities", "yaws"), ()),
    "Waypoint": (Waypoint, ("position", "gain", "max_speed", "yaw"), ()),
}
_NAMES = {cls: name for name, (cls, _, _) in _CLASSES.items()}

Saveable = Union[
    FuzzySystem,
    FuzzyPID,
    PID,
    Tricopter,
    VelocityController,
    VelocitySteps,
    Waypoint,
    "TSK",
    "Mamdani",
]
PathLike = Union[str, "os.PathLike[str]"]


def _type_name(obj: object) -> str:
    name = _NAMES.get(type(obj))
    if name is None:
        raise TypeError(
            f"obj must be one of {', '.join(_CLASSES)}, fls.TSK or fls.Mamdani, got "
            f"{type(obj).__name__}"
        )
    return name


def _plain(value: Any) -> Any:
    """``value`` with numpy arrays and scalars as lists and Python numbers (exact)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _fields(cls: type) -> tuple[list[str], str | None, tuple[str, ...]]:
    """The named constructor parameters, the keyword-dict one (or None) and the memory."""
    _, parameters, memory = _CLASSES[_NAMES[cls]]
    named = [p for p in parameters if not p.startswith("**")]
    rest = [p[2:] for p in parameters if p.startswith("**")]
    return named, (rest[0] if rest else None), memory


def to_dict(self: Saveable) -> dict[str, Any]:
    """The object as a dict of plain JSON types: every constructor argument by its name
    (``**params`` / ``**gains`` as one dict entry) and the memory (``integral`` and ``rate`` of
    a controller, ``state`` and ``time`` of a vehicle). ``type(obj).from_dict`` reads it."""
    named, rest, memory = _fields(type(self))
    if hasattr(self, "__getnewargs_ex__"):
        args, kwargs = self.__getnewargs_ex__()
    else:
        args, kwargs = self.__getnewargs__(), {}
    data = dict(zip(named, args))
    data.update((k, v) for k, v in kwargs.items() if k in named)
    if rest is not None:
        data[rest] = {k: v for k, v in kwargs.items() if k not in named}
    if "system" in named:
        data["system"] = _system_plain(data.get("system"))
    data = {k: _plain(data[k]) for k in [*named, *([rest] if rest else [])]}
    if memory:
        data.update(zip(memory, _plain(self.__getstate__())))
    return data


def _system_plain(system: Any) -> Any:
    """A controller's ``system`` (an ``fls`` system or None) as JSON values."""
    if system is None:
        return None
    from . import fls

    return {"type": f"fls.{type(system).__name__}", "data": fls.to_plain(system)}


def _system_unplain(owner: str, value: Any) -> Any:
    """The inverse of :func:`_system_plain`, errors naming ``owner.system``."""
    if value is None:
        return None
    from . import fls

    if not isinstance(value, dict) or set(value) != {"type", "data"}:
        raise ValueError(f"invalid {owner}.system: expected null or {{'type', 'data'}}")
    if value["type"] not in _FLS_TYPES:
        raise ValueError(f"invalid {owner}.system.type = {value['type']!r}: expected {_FLS_TYPES}")
    try:
        return fls.from_plain(value["type"][4:], value["data"])
    except ValueError as e:
        raise ValueError(f"invalid {owner}.system: {e}") from e


def _check_plain(owner: str, path: str, value: Any) -> None:
    """Every leaf of a field is a number (not a bool) or None; lists and str-keyed dicts."""
    if value is None or (isinstance(value, (int, float)) and not isinstance(value, bool)):
        return
    if isinstance(value, list):
        for i, v in enumerate(value):
            _check_plain(owner, f"{path}[{i}]", v)
        return
    if isinstance(value, dict):
        for k, v in value.items():
            if not isinstance(k, str):
                raise ValueError(f"invalid {owner}.{path}: a key is {k!r}, expected a str")
            _check_plain(owner, f"{path}.{k}", v)
        return
    raise ValueError(
        f"invalid {owner}.{path} = {value!r}: expected a number, null, a list or an object"
    )


def _same_keys(owner: str, path: str, given: Any, written: Any) -> None:
    """The nested dicts of ``given`` have the keys ``to_dict`` writes, no more, no fewer."""
    if not (isinstance(given, dict) and isinstance(written, dict)):
        return
    for k in given:
        if k not in written:
            raise ValueError(
                f"invalid {owner}.{path}: unknown field {k!r}; expected the fields {list(written)}"
            )
    for k in written:
        if k not in given:
            raise ValueError(f"invalid {owner}.{path}: missing field {k!r}")
        _same_keys(owner, f"{path}.{k}", given[k], written[k])


def _default_dict(cls: type) -> dict[str, Any] | None:
    """``to_dict`` of ``cls()``, or None if the constructor has required arguments."""
    try:
        return to_dict(cls())
    except TypeError:
        return None


def from_dict(cls: type, data: dict[str, Any]) -> Any:
    """The object described by ``data`` (as written by ``to_dict``), with its memory.

    ``data`` is not modified. A non-dict ``data`` is a ``TypeError``; a missing or unknown
    field, a field of a wrong type (a bool or a str for a number, ...) or an invalid value is a
    ``ValueError`` naming the field."""
    name = _NAMES[cls]
    if not isinstance(data, dict):
        raise TypeError(f"data must be a dict (from {name}.to_dict()), got {type(data).__name__}")
    named, rest, memory = _fields(cls)
    fields = [*named, *([rest] if rest else []), *memory]
    for k in data:
        if k not in fields:
            raise ValueError(f"invalid {name} data: unknown field {k!r}; expected {fields}")
    # a file written before controllers took a system has none
    data = {"system": None, **data} if "system" in fields else data
    for k in fields:
        if k not in data:
            raise ValueError(f"invalid {name} data: missing field {k!r}")
        if k != "system":
            _check_plain(name, k, data[k])
    # the nested dicts (parameters, gains, state) against those of a default object, if the
    # class has one, so that their unknown keys are named like the others
    template = _default_dict(cls)
    if template is not None:
        for k in fields:
            _same_keys(name, k, data[k], template[k])
    kwargs = {k: data[k] for k in named}
    if "system" in kwargs:
        kwargs["system"] = _system_unplain(name, kwargs["system"])
    if rest is not None:
        if not isinstance(data[rest], dict):
            raise ValueError(f"invalid {name}.{rest} = {data[rest]!r}: expected an object")
        kwargs.update(data[rest])
    try:
        obj = cls(**kwargs)
        if memory:
            obj.__setstate__(tuple(data[k] for k in memory))
    except (TypeError, ValueError) as e:
        # the core's message names the parameter, which is the field
        raise ValueError(f"invalid {name} data: {e}") from e
    written = to_dict(obj)
    # (a system is checked by fls.from_plain: it writes its sets back in another form)
    for k in fields:
        if k != "system":
            _same_keys(name, k, data[k], written[k])
    return obj


def _install() -> None:
    """``to_dict`` and ``from_dict`` on each class (the methods of the stubs in _core.pyi)."""
    for cls, _, _ in _CLASSES.values():
        cls.to_dict = to_dict  # type: ignore[attr-defined]

        def from_dict_method(cls: type, data: dict[str, Any]) -> Any:
            return from_dict(cls, data)

        from_dict_method.__doc__ = from_dict.__doc__
        from_dict_method.__name__ = from_dict_method.__qualname__ = "from_dict"
        cls.from_dict = classmethod(from_dict_method)  # type: ignore[attr-defined]


_install()


def atomic_write(path: PathLike, write: Callable[[str], None]) -> None:
    """Call ``write(tmp)`` on a new file beside ``path``, then move it onto ``path`` in one
    step (``os.replace``): readers see the old file or the whole new one, and an error leaves
    no partial file (the temporary file is removed). The file gets the usual permissions
    (0o666 less the umask). The folder must exist. A symbolic link is kept (its target is
    replaced); a path that is not a regular file (``/dev/stdout``, a FIFO, ``/dev/full``) is
    written in place, as there is nothing to replace."""
    try:
        st = os.stat(path)  # follows links
    except FileNotFoundError:
        st = None
    if st is not None and not stat.S_ISREG(st.st_mode):
        write(os.fspath(path))
        return
    p = pathlib.Path(os.path.realpath(path) if st is not None else path)
    tmp = p.with_name(f".{p.name}.{secrets.token_hex(6)}.tmp")
    os.close(os.open(tmp, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
    try:
        write(str(tmp))
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, p)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


#: The ``type`` entries of the general systems, read and written by ``it2fpid.fls``.
_FLS_TYPES = ("fls.TSK", "fls.Mamdani")


def _document(obj: Any) -> dict[str, Any]:
    from . import fls

    if isinstance(obj, (fls.TSK, fls.Mamdani)):
        name, data = f"fls.{type(obj).__name__}", fls.to_plain(obj)
    else:
        name, data = _type_name(obj), to_dict(obj)
    return {"schema": SCHEMA, "version": VERSION, "type": name, "data": data}


def save(obj: Saveable, path: PathLike) -> None:
    """Write ``obj`` to ``path`` as JSON: ``{"schema": "it2fpid", "version": 1, "type":
    "<class name>", "data": obj.to_dict()}``. The file is written atomically (a temporary file
    beside it, then ``os.replace``), so an error leaves the old file or none. An object of
    another class is a ``TypeError``; an unwritable path raises its ``OSError``."""
    text = json.dumps(_document(obj), indent=1, allow_nan=False) + "\n"

    def write(tmp: str) -> None:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)

    atomic_write(path, write)


def load(path: PathLike) -> Saveable:
    """The object saved in ``path`` by :func:`save`, with its memory (it continues
    bit-identically). A missing or unreadable file raises its ``OSError``; a file that is not
    JSON, of another schema, of a newer version, of an unknown type, or with a missing,
    unknown or invalid field is a ``ValueError`` naming the file and the entry."""
    raw = pathlib.Path(path).read_bytes()
    try:
        document = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}: not an it2fpid file: not UTF-8 text ({e})") from None
    except json.JSONDecodeError as e:
        raise ValueError(f"{path}: not an it2fpid file: invalid JSON ({e})") from None
    try:
        return _from_document(document)
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from e


def _from_document(document: Any) -> Saveable:
    if not isinstance(document, dict):
        raise ValueError(
            f"not an it2fpid file: expected a JSON object, got {type(document).__name__}"
        )
    keys = ["schema", "version", "type", "data"]
    for k in document:
        if k not in keys:
            raise ValueError(f"invalid file entry {k!r}: unknown; expected {keys}")
    for k in keys:
        if k not in document:
            raise ValueError(f"invalid file: missing entry {k!r}")
    schema, version, name, data = (document[k] for k in keys)
    if schema != SCHEMA:
        raise ValueError(f"invalid schema = {schema!r}: expected {SCHEMA!r}")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise ValueError(f"invalid version = {version!r}: expected an integer >= 1")
    if version > VERSION:
        raise ValueError(
            f"invalid version = {version}: this it2fpid reads version {VERSION} or older; "
            "the file was written by a newer it2fpid"
        )
    if name not in _CLASSES and name not in _FLS_TYPES:
        raise ValueError(f"invalid type = {name!r}: expected one of {[*_CLASSES, *_FLS_TYPES]}")
    if not isinstance(data, dict):
        raise ValueError(f"invalid data = {data!r}: expected an object")
    if name in _FLS_TYPES:
        from . import fls

        return fls.from_plain(name[4:], data)
    return from_dict(_CLASSES[name][0], data)
