# SPDX-License-Identifier: Apache-2.0
"""Output written under a temporary name beside its destination and renamed into place."""

import contextlib
import os
import shutil
import tempfile

# Temporaries get an unguessable name (mkstemp/mkdtemp) and are removed by the process that made
# them. Nothing here removes files by their name: a name (or a PID in it) proves nothing about
# who made a file, so a killed run's leftover stays, and being unguessable it never collides.


def _prefix(path):
    return "." + os.path.basename(path) + ".irnuc-tmp-py."


def _umask():
    umask = os.umask(0)
    os.umask(umask)
    return umask


@contextlib.contextmanager
def replacing_file(path, mode="w", **open_kw):
    """Opens a temporary file beside `path` for writing (open()'s `mode` and keywords) and
    renames it over `path` when the block ends; on an exception the temporary is removed and
    `path` is left as it was."""
    folder = os.path.dirname(path) or "."
    fd, tmp = tempfile.mkstemp(prefix=_prefix(path), dir=folder)
    try:
        with os.fdopen(fd, mode, **open_kw) as f:
            yield f
        # mkstemp makes the file private (0600); give it the permissions a plain open would.
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def save_figure(fig, path, **savefig_kw):
    """Saves a Matplotlib figure as PNG at `path` through replacing_file."""
    with replacing_file(path, "wb") as f:
        fig.savefig(f, format="png", **savefig_kw)


def _replace_dir(tmp, out, marker):
    """Renames the finished folder `tmp` to `out`, replacing an earlier one holding `marker`."""
    if os.path.lexists(out):
        if not os.path.isdir(out) or os.path.islink(out):
            raise FileExistsError(f"{out} exists and is not a folder")
        if os.listdir(out) and not os.path.exists(os.path.join(out, marker)):
            raise FileExistsError(f"{out} exists and is not an irnuc report (no {marker}); "
                                  "choose another output folder")
        old = tempfile.mkdtemp(prefix=_prefix(out), suffix=".old",
                               dir=os.path.dirname(out) or ".")
        os.rmdir(old)
        os.rename(out, old)
        try:
            os.rename(tmp, out)
        except OSError:
            os.rename(old, out)
            raise
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.rename(tmp, out)


@contextlib.contextmanager
def replacing_folder(out_dir, marker):
    """Yields a temporary folder beside the absolute path `out_dir` (its parent is created) and
    renames it to `out_dir` when the block ends. An existing `out_dir` is replaced only when it
    is empty or holds `marker` (an earlier report), else FileExistsError; on any exception the
    temporary folder is removed and `out_dir` is left as it was."""
    parent = os.path.dirname(out_dir)
    os.makedirs(parent, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix=_prefix(out_dir), dir=parent)
    try:
        yield tmp
        # mkdtemp makes the folder private (0700); give it the permissions a plain mkdir would.
        os.chmod(tmp, 0o777 & ~_umask())
        _replace_dir(tmp, out_dir, marker)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
