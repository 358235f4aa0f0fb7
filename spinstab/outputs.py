"""Output paths of the command line, checked before any computation.

Every command that writes files (``campbell --plot``, ``simulate --plot``,
``convergence --plot``, ``figures --out``, ``report --out``) checks its output
path with :func:`check_output_dir` or :func:`check_output_file` *before* it
reads a configuration's physics or starts a computation, and creates what is
missing with :func:`make_output_dir` / :func:`make_output_parent` only once
every input is valid, just before it writes. So a bad path costs nothing
(exit 2 with the path and the reason, not a traceback after the run) and an
invalid input leaves nothing behind.

Rules: a missing folder (and its missing parents) is created; an existing
file where a folder is needed, a folder where a file is needed, a place where
nothing can be created (read-only, ``/proc``, no permission) and a figure
format matplotlib cannot write are :class:`~spinstab.errors.ConfigError`
naming the option and the path.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import ConfigError

__all__ = ["image_formats", "check_output_dir", "check_output_file", "make_output_dir",
           "make_output_parent"]


def image_formats() -> dict:
    """Figure formats matplotlib can write: ``{extension: description}``."""
    from matplotlib.backend_bases import FigureCanvasBase

    return dict(FigureCanvasBase.get_supported_filetypes())


def _existing_ancestor(path: Path, key: str) -> Path:
    """The nearest existing ancestor of ``path`` (which itself does not exist)."""
    parent = path.parent
    while not parent.exists():
        if parent == parent.parent:
            break
        parent = parent.parent
    if parent.exists() and not parent.is_dir():
        raise ConfigError(key, f"cannot create {path}: {parent} is a file, not a folder")
    return parent


def _probe_writable(folder: Path, key: str, target: Path) -> None:
    """Raise unless a folder can be created in ``folder`` (tried and removed again)."""
    try:
        probe = tempfile.mkdtemp(prefix=".spinstab-probe-", dir=folder)
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise ConfigError(key, f"cannot write {target}: nothing can be created in {folder} "
                          f"({reason})") from None
    os.rmdir(probe)


def check_output_dir(path, key: str = "--out") -> Path:
    """Check that ``path`` is, or can become, a writable folder; create nothing.

    Parameters
    ----------
    path : str or Path
        The output folder.
    key : str
        Option named in the error, e.g. ``"--out"``.

    Returns
    -------
    Path

    Raises
    ------
    ConfigError
        ``path`` is an existing file, or nothing can be written there.
    """
    path = Path(path)
    if str(path) == "":
        raise ConfigError(key, "needs a folder name, got an empty string")
    if path.exists():
        if not path.is_dir():
            raise ConfigError(key, f"{path} is an existing file, not a folder; give a folder "
                              "(it is created when missing)")
        _probe_writable(path, key, path)
        return path
    _probe_writable(_existing_ancestor(path, key), key, path)
    return path


def check_output_file(path, key: str = "--plot", figure: bool = True) -> Path:
    """Check that ``path`` can be written (a figure: in a format matplotlib knows).

    Parameters
    ----------
    path : str or Path
        The output file.
    key : str
        Option named in the error.
    figure : bool
        The file is a matplotlib figure: its extension must name a format
        matplotlib can write (png, pdf, svg, ...).

    Returns
    -------
    Path

    Raises
    ------
    ConfigError
    """
    path = Path(path)
    if str(path) == "" or path.name == "":
        raise ConfigError(key, "needs a file name, got an empty string")
    if figure:
        formats = image_formats()
        ext = path.suffix[1:].lower()
        if not ext:
            raise ConfigError(key, f"{path} has no extension; name the format, one of "
                              f"{', '.join(sorted(formats))}")
        if ext not in formats:
            raise ConfigError(key, f"{path}: unsupported figure format '.{ext}'; supported: "
                              f"{', '.join(sorted(formats))}")
    if path.is_dir():
        raise ConfigError(key, f"{path} is a folder; give a file name")
    parent = path.parent if str(path.parent) else Path(".")
    if parent.exists():
        if not parent.is_dir():
            raise ConfigError(key, f"cannot write {path}: {parent} is a file, not a folder")
        folder = parent
    else:
        folder = _existing_ancestor(parent, key)
    if path.exists() and not os.access(path, os.W_OK):
        raise ConfigError(key, f"cannot write {path}: the existing file is read-only")
    _probe_writable(folder, key, path)
    return path


def make_output_dir(path, key: str = "--out") -> Path:
    """Create the folder ``path`` (and missing parents) after :func:`check_output_dir`."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(key, f"cannot create {path}: {exc.strerror or exc}") from None
    return path


def make_output_parent(path, key: str = "--plot") -> Path:
    """Create the missing parent folders of the file ``path``; return ``path``."""
    path = Path(path)
    make_output_dir(path.parent if str(path.parent) else Path("."), key)
    return path
