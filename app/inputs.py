"""File-valued keys and uploads of the dashboard (no panel import).

In the app a key that can hold a file (``rail.outline``, ``noise.*_decay_file``,
``noise.modal_wheel_file``, a roughness key given a CSV instead of a built-in
name: any text key whose value is not one of its built-in names) never takes a
server path from the URL, a loaded configuration or a typed setting. Its value
is one of

- a built-in name or ``none``;
- ``upload:<sha256>/<name>``: a file uploaded in the browser, checked here
  (size cap ``RAILMODEL_MAX_FILE_BYTES``, default 5 MB; UTF-8 text without NUL
  bytes) and kept in a bounded in-memory store of this process;
- a relative file name inside the operator's data folder ``RAILMODEL_DATA_DIR``.

Anything else is refused with one message that does not depend on whether a
path exists or what it holds. :func:`solver_config` turns the two file forms
into files the solver's readers open (uploads as private temporary copies).
:func:`read_upload` is the one place upload bytes are checked and decoded.
"""

from __future__ import annotations

import functools
import hashlib
import os
import re
import stat
import tempfile
import threading
from collections import OrderedDict
from pathlib import PurePosixPath
from typing import Any, Mapping

from railmodel.config import KEYS
from railmodel.errors import InputError

__all__ = ["ENV_DATA_DIR", "ENV_MAX_BYTES", "ENV_MAX_SESSIONS", "UPLOAD_PREFIX",
           "max_file_bytes", "max_sessions", "read_upload", "register_upload",
           "is_file_value", "check_file_value", "solver_config", "file_keys"]

ENV_DATA_DIR = "RAILMODEL_DATA_DIR"
ENV_MAX_BYTES = "RAILMODEL_MAX_FILE_BYTES"
ENV_MAX_SESSIONS = "RAILMODEL_MAX_SESSIONS"
DEFAULT_MAX_BYTES = 5 * 1024 * 1024
#: the cap cannot be raised above this (a 2 GB container must survive several at once)
HARD_MAX_BYTES = 100 * 1024 * 1024
DEFAULT_MAX_SESSIONS = 40
UPLOAD_PREFIX = "upload:"
_NO_FILE = ("", "none", "default")
#: uploads kept per process: at most this many files and bytes in all
_UPLOAD_COUNT, _UPLOAD_TOTAL = 64, 64 * 1024 * 1024

_LOCK = threading.Lock()
_UPLOADS: "OrderedDict[str, tuple[str, bytes]]" = OrderedDict()
_TMPDIR: str | None = None


def _env_int(name: str, default: int, low: int, high: int) -> int:
    raw = os.environ.get(name, "").strip()
    if not raw:
        return default
    try:
        v = int(float(raw))
    except ValueError:
        raise InputError(name, raw, f"an integer in [{low}, {high}]") from None
    if not low <= v <= high:
        raise InputError(name, raw, f"an integer in [{low}, {high}]")
    return v


def max_file_bytes() -> int:
    """Upload size cap in bytes (``RAILMODEL_MAX_FILE_BYTES``, default 5 MB)."""
    return _env_int(ENV_MAX_BYTES, DEFAULT_MAX_BYTES, 1024, HARD_MAX_BYTES)


def max_sessions() -> int:
    """Sessions one server process serves at once (``RAILMODEL_MAX_SESSIONS``)."""
    return _env_int(ENV_MAX_SESSIONS, DEFAULT_MAX_SESSIONS, 1, 10000)


def _mb(n: int) -> str:
    return f"{n / 2 ** 20:g} MB"


def safe_name(name) -> str:
    """A file name fit to show and store: base name, printable, at most 80 characters."""
    base = PurePosixPath(str(name).replace("\\", "/")).name
    base = re.sub(r"[\x00-\x1f\x7f]", "", base)[:80]
    return base or "upload"


def read_upload(data: bytes, name: str, field: str) -> str:
    """Checked text of uploaded bytes: size cap, UTF-8 (BOM allowed), no NUL bytes."""
    label = safe_name(name)
    cap = max_file_bytes()
    if data is None or len(data) == 0:
        raise InputError(field, label, "a non-empty text file")
    if len(data) > cap:
        raise InputError(field, f"{label} ({len(data) / 2 ** 20:.1f} MB)",
                         f"a file of at most {_mb(cap)}")
    if b"\x00" in data:
        raise InputError(field, label, "a UTF-8 text file (this one is binary)")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(field, label, "a UTF-8 text file") from None


def register_upload(data: bytes, name: str, field: str) -> str:
    """Keep checked upload bytes in memory; the ``upload:<sha256>/<name>`` value for a key."""
    read_upload(data, name, field)
    label = safe_name(name)
    token = f"{UPLOAD_PREFIX}{hashlib.sha256(data).hexdigest()[:24]}/{label}"
    with _LOCK:
        _UPLOADS[token] = (label, bytes(data))
        _UPLOADS.move_to_end(token)
        while len(_UPLOADS) > _UPLOAD_COUNT or \
                sum(len(v[1]) for v in _UPLOADS.values()) > _UPLOAD_TOTAL:
            _UPLOADS.popitem(last=False)
    return token


def file_keys() -> list[str]:
    """Text keys that can hold a file: free text whose doc says file/CSV/path, or a key
    with built-in names whose doc offers a path in their place."""
    return list(_file_keys())


@functools.cache
def _file_keys() -> tuple[str, ...]:
    """:func:`file_keys`, once (the key table is fixed; every config change asked for
    it once per key)."""
    def names_a_file(m) -> bool:
        doc = m.doc.lower()
        if m.choices:  # a built-in name, or a file in its place ("... or a CSV path")
            return "path" in doc
        return "file" in doc or "csv" in doc or "path" in doc

    return tuple(k for k, m in KEYS.items() if m.kind in ("str", "str?") and names_a_file(m))


def _builtin(key: str, value) -> bool:
    meta = KEYS[key]
    if value is None:
        return True
    s = str(value).strip()
    if meta.choices:
        return s in meta.choices or s.lower() in _NO_FILE and "none" in meta.choices
    return s.lower() in _NO_FILE


def is_file_value(key: str, value) -> bool:
    """Whether ``value`` of ``key`` names a file (not a built-in name or none)."""
    return key in KEYS and key in _file_keys() and not _builtin(key, value)


def _allowed(key: str) -> str:
    meta = KEYS[key]
    names = ", ".join(meta.choices) if meta.choices else "none"
    return (f"{names}; or a file uploaded in the browser, or a file name in the server's "
            f"data folder ({ENV_DATA_DIR}); server paths are not accepted")


def _data_dir() -> str | None:
    d = os.environ.get(ENV_DATA_DIR, "").strip()
    return os.path.realpath(d) if d else None


def _data_file(name: str) -> str | None:
    """The regular file ``name`` inside the data folder (at most the size cap), else None."""
    root = _data_dir()
    if root is None or not name or "\x00" in name or "\\" in name or name.startswith("~"):
        return None
    rel = PurePosixPath(name)
    if rel.is_absolute() or ".." in rel.parts:
        return None
    real = os.path.realpath(os.path.join(root, *rel.parts))
    if os.path.commonpath([real, root]) != root or real == root:
        return None
    try:
        st = os.stat(real)
    except OSError:
        return None
    if not stat.S_ISREG(st.st_mode) or st.st_size > max_file_bytes():
        return None
    return real


def check_file_value(key: str, value):
    """``value`` if ``key`` may hold it in the app; else the path-agnostic InputError."""
    if not is_file_value(key, value):
        return value
    s = str(value).strip()
    if s.startswith(UPLOAD_PREFIX):
        with _LOCK:
            known = s in _UPLOADS
        if known:
            return s
        raise InputError(key, safe_name(s[len(UPLOAD_PREFIX):]),
                         "a file uploaded in this session (upload it again)")
    if _data_file(s) is None:
        raise InputError(key, value, _allowed(key))
    return s


def _tmpdir() -> str:
    global _TMPDIR
    if _TMPDIR is None or not os.path.isdir(_TMPDIR):
        _TMPDIR = tempfile.mkdtemp(prefix="railmodel-uploads-")  # mode 0700
    return _TMPDIR


def _upload_path(token: str) -> str:
    with _LOCK:
        hit = _UPLOADS.get(token)
    if hit is None:
        raise InputError("upload", safe_name(token[len(UPLOAD_PREFIX):]),
                         "a file uploaded in this session (upload it again)")
    label, data = hit
    digest = token[len(UPLOAD_PREFIX):].split("/", 1)[0]
    suffix = PurePosixPath(label).suffix.lower()
    suffix = suffix if re.fullmatch(r"\.[a-z0-9]{1,5}", suffix) else ".txt"
    path = os.path.join(_tmpdir(), digest + suffix)
    if not os.path.exists(path):
        fd, tmp = tempfile.mkstemp(dir=_tmpdir())
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    return path


def solver_config(cfg: Mapping[str, Any]) -> dict:
    """``cfg`` with upload and data-folder names replaced by files the solver opens."""
    out = dict(cfg)
    for key, value in cfg.items():
        if not is_file_value(key, value):
            continue
        s = str(value).strip()
        if s.startswith(UPLOAD_PREFIX):
            out[key] = _upload_path(s)
        else:
            real = _data_file(s)
            if real is None:
                raise InputError(key, value, _allowed(key))
            out[key] = real
    return out


def uploads_in(obj) -> dict:
    """The uploads (token -> (name, bytes)) that ``obj`` (nested tuples, lists, dicts of a
    configuration) names, for a compute process that has no upload store of its own."""
    out: dict = {}

    def walk(v) -> None:
        if isinstance(v, str):
            if v.startswith(UPLOAD_PREFIX):
                with _LOCK:
                    hit = _UPLOADS.get(v.strip())
                if hit is not None:
                    out[v.strip()] = hit
        elif isinstance(v, dict):
            for x in v.values():
                walk(x)
        elif isinstance(v, (tuple, list)):
            for x in v:
                walk(x)

    walk(obj)
    return out


def adopt_uploads(uploads: dict) -> None:
    """Keep uploads sent by the server (:func:`uploads_in`) in this process's store; they
    were checked when uploaded and are checked again here."""
    for token, (name, data) in uploads.items():
        if register_upload(data, name, "upload") != token:
            raise InputError("upload", safe_name(name), "the file as it was uploaded")
