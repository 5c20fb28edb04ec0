"""Output files written atomically: a temporary file in the same folder, then
``os.replace``, so a reader (or a resumed sweep) never sees half a table. The
file gets the permissions any file the user creates gets (0666 less the umask),
not mkstemp's private 0600."""
import os
import tempfile

import yaml


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def make_readable(path):
    """Give a file from mkstemp the permissions a new file of the user gets."""
    os.chmod(path, 0o666 & ~_umask())


def _atomic(path, write, binary=False):
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", dir=folder)
    try:
        with (os.fdopen(fd, "wb") if binary else os.fdopen(fd, "w", newline="")) as fh:
            write(fh)
            if binary:            # on disk before it replaces the file it supersedes
                fh.flush()
                os.fsync(fh.fileno())
        make_readable(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_through(path, write, suffix=""):
    """Atomically write a file with a writer that takes a path (meshio, for one):
    ``write(tmp)`` fills a temporary file of the folder (named with ``suffix``, for
    writers that read the format from it), which then replaces ``path``."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=suffix, dir=folder)
    os.close(fd)
    try:
        write(tmp)
        make_readable(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_csv(df, path, **kw):
    """Write a pandas DataFrame as CSV atomically (no index)."""
    _atomic(path, lambda fh: df.to_csv(fh, index=False, **kw))


def write_yaml(data, path, header=""):
    """Write a mapping as YAML atomically, with an optional comment header."""
    def write(fh):
        if header:
            fh.write("".join(f"# {line}\n" for line in header.splitlines()))
        yaml.safe_dump(data, fh, sort_keys=False)
    _atomic(path, write)


def write_text(text, path):
    _atomic(path, lambda fh: fh.write(text))


def write_npz(arrays, path):
    """Write named numpy arrays as an uncompressed .npz atomically (synced to disk)."""
    import numpy as np
    _atomic(path, lambda fh: np.savez(fh, **arrays), binary=True)


def write_bytes(data, path):
    """Write bytes atomically (synced to disk)."""
    _atomic(path, lambda fh: fh.write(data), binary=True)
