"""Machine output: certified results as JSON-ready data (every number a decimal string).

Conventions: a :class:`~eo_reference.precision.Certified` becomes its certified decimal text;
an angle becomes ``{"deg", "rad", "dms"}``; lengths stay in the input's unit.
"""

from __future__ import annotations

import json
from typing import Any

from .angles import AngleValue, render_angle
from .precision import Certified


def render(obj: Any, normalise_dms: bool = False) -> Any:
    """Replace certified leaves by text, angles by {deg, rad, dms}, recursively."""
    if isinstance(obj, AngleValue):
        return render_angle(obj, normalise_dms=normalise_dms)
    if isinstance(obj, Certified):
        return obj.text
    if isinstance(obj, dict):
        return {k: render(v, normalise_dms) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [render(v, normalise_dms) for v in obj]
    return obj


def dumps(obj: Any) -> str:
    """Deterministic JSON text (UTF-8 characters kept, keys in insertion order)."""
    return json.dumps(obj, ensure_ascii=False, indent=2)


def brief(text: str, digits: int = 4) -> str:
    """A certified decimal for a human: ``digits`` significant digits (via mpmath at 40 digits)."""
    from mpmath import nstr

    from .precision import decimal_fraction, to_mpf, working_precision

    with working_precision(40):
        return nstr(to_mpf(decimal_fraction(text)), digits)


def short_dms(deg_text: str, places: int = 4) -> str:
    """A certified angle for a human: DMS with seconds to ``places`` decimals (exact rounding)."""
    from .angles import format_dms
    from .precision import decimal_fraction

    return format_dms(decimal_fraction(deg_text), places)


def write_atomic(path, text: str | bytes, inputs=()) -> None:
    """Write ``text`` (UTF-8; or ``bytes`` as they are, e.g. a PNG) to ``path`` atomically (a temporary
    file beside the target — beside where a link points, so that the rename stays on one file system —,
    then a rename), with the mode a new file gets from the umask (or the file's own).

    Refused with ``output-path`` as :func:`check_output_path` says, and when the temporary file cannot be
    made or renamed into place.
    """
    import os
    import tempfile
    from pathlib import Path

    from .errors import EOError

    path = Path(path)
    target = check_output_path(path, inputs)
    try:   # a short name: a target of the longest legal name still leaves room for it
        fd, tmp = tempfile.mkstemp(prefix=".eo-", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        raise EOError("output-path", f"{path} cannot be written: {exc.strerror or exc}") from None
    try:
        with (os.fdopen(fd, "wb") if isinstance(text, bytes) else os.fdopen(fd, "w", encoding="utf-8", newline="")) as fh:
            fh.write(text)
        os.chmod(tmp, _mode_for(target))   # mkstemp makes 0600; keep the file's mode, or the umask's default
        os.replace(tmp, target)
    except OSError as exc:
        raise EOError("output-path", f"{path} cannot be written: {exc.strerror or exc}") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _mode_for(target) -> int:
    import os
    import stat

    if target.exists():
        return stat.S_IMODE(target.stat().st_mode)
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def check_output_path(path, inputs=()):
    """The resolved target of an output ``path``, or ``output-path`` if it is a folder, something else that is
    not a regular file (a device such as /dev/null, a FIFO, a socket: the atomic rename would replace it), its folder
    is missing, or it is one of ``inputs`` (the same file by any name: a link counts too)."""
    import os
    from pathlib import Path

    from .errors import EOError

    path = Path(path)
    try:
        target = path.resolve()
        if path.is_dir():
            raise EOError("output-path", f"{path} is a folder")
        if path.exists() and not path.is_file():
            raise EOError("output-path", f"{path} is not a regular file (a device, FIFO or socket): it is not replaced")
        if path.exists() and not os.access(target, os.W_OK):   # the rename would replace it all the same
            raise EOError("output-path", f"{path} is read-only for this user: it is not replaced")
        if not target.parent.is_dir():    # a link's target counts: that is where the file goes
            raise EOError("output-path", f"the folder of {path}{'' if target == path.absolute() else f' (-> {target})'} "
                          "does not exist")
    except (OSError, RuntimeError) as exc:    # a symlink loop (RuntimeError on Python 3.11), a name too long, …
        raise EOError("output-path", f"{path} cannot be written: {getattr(exc, 'strerror', None) or exc}") from None
    for other in inputs:
        if other is None:
            continue
        other = Path(other)
        try:
            same = other.resolve() == target
        except (OSError, RuntimeError):    # an input that is a symlink loop is no file this path can name
            continue
        if not same and path.exists() and other.exists():
            try:
                same = os.path.samefile(path, other)
            except OSError:
                same = False
        if same:
            raise EOError("output-path", f"{path} is also an input of this command: it is not overwritten")
    return target
