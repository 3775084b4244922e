"""The one check every writer of outputs (renders, contact sheets) makes before writing anything."""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence

from bary_comp.errors import UsageError


def _identity(path: str) -> tuple[int, int] | None:
    try:
        st = os.stat(path)
    except OSError:
        return None
    return (st.st_dev, st.st_ino)


def check_outputs(
    paths: Sequence[str],
    input_files: Iterable[str],
    input_dirs: Iterable[str],
    *,
    replace: bool,
    example: str,
    keep_option: bool = False,
) -> None:
    """Refuse an output that is an input file (by path, link or hard link), sits in an input
    directory (the next scan would take it for an input frame), is a directory (``example`` names
    a file to give instead), or exists when ``replace`` is false (``keep_option``: the render's
    --skip-existing is offered too)."""
    files = list(input_files)
    real_inputs = {os.path.realpath(p) for p in files}
    inode_inputs = {i for i in map(_identity, files) if i}
    dirs = {os.path.realpath(d) for d in input_dirs}
    for path in paths:
        real = os.path.realpath(path)
        if real in real_inputs or _identity(path) in inode_inputs:
            raise UsageError(f"-o: {path} would overwrite an input file; choose another output name")
        if os.path.dirname(real) in dirs:
            raise UsageError(
                f"-o: {path} is inside the input directory {os.path.dirname(real)}; "
                "write outputs elsewhere so the inputs stay one sequence"
            )
        if os.path.isdir(path):
            raise UsageError(f"-o: {path} is a directory; give a file name such as {path.rstrip('/')}/{example}")
    existing = [p for p in paths if os.path.lexists(p)]
    if existing and not replace:
        more = f" and {len(existing) - 1} more" if len(existing) > 1 else ""
        keep = " or --skip-existing to keep" if keep_option else ""
        raise UsageError(f"-o: {existing[0]}{more} already exist(s); use --overwrite to replace{keep}")
