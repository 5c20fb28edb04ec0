"""Output files (taichi_crusher.io): atomic, and readable like any file the user creates."""
import os
import stat

import pandas as pd

from taichi_crusher import io


def test_tables_get_the_umask_permissions_not_0600(tmp_path):
    """mkstemp makes 0600 files; a table written under umask 022 must be 0644
    (others on a shared machine can open it), under 077 0600, and no temporary
    file is left behind."""
    old = os.umask(0o022)
    try:
        io.write_csv(pd.DataFrame({"a": [1, 2]}), tmp_path / "t.csv")
        io.write_text("x", tmp_path / "r.md")
        os.umask(0o077)
        io.write_yaml({"k": 1}, tmp_path / "c.yaml")
    finally:
        os.umask(old)
    mode = lambda name: stat.S_IMODE(os.stat(tmp_path / name).st_mode)  # noqa: E731
    assert mode("t.csv") == 0o644 and mode("r.md") == 0o644
    assert mode("c.yaml") == 0o600
    assert pd.read_csv(tmp_path / "t.csv")["a"].tolist() == [1, 2]
    assert sorted(os.listdir(tmp_path)) == ["c.yaml", "r.md", "t.csv"]


def test_a_writer_that_fails_leaves_the_old_file_and_no_temporary(tmp_path):
    """io.write_through (meshio's path-taking writer): the new file replaces the old one
    only when written whole; a writer that fails part way leaves the old file as it was
    and no temporary file behind."""
    target = tmp_path / "balls_000.vtu"
    io.write_through(target, lambda tmp: open(tmp, "w").write("first"), ".vtu")
    assert target.read_text() == "first"

    def broken(tmp):
        assert tmp.endswith(".vtu")          # writers that take the format from the name
        open(tmp, "w").write("half")
        raise OSError("disk full")
    try:
        io.write_through(target, broken, ".vtu")
    except OSError:
        pass
    else:
        raise AssertionError("the writer's error was swallowed")
    assert target.read_text() == "first"
    assert os.listdir(tmp_path) == ["balls_000.vtu"]
