"""doors.atomic: a file appears whole or not at all, a failed write leaves nothing behind and
names the target, and files get the umask's permissions (an overwritten one keeps its mode)."""

import errno
import json
import os
import stat

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402
import torch  # noqa: E402

from doors.atomic import atomic_path, save_figure, save_torch, write_json, write_text  # noqa: E402


def leftovers(directory):
    return sorted(p.name for p in directory.iterdir() if p.name.startswith("."))


def test_writers_write_and_leave_no_temporary_file(tmp_path):
    write_text(tmp_path / "a" / "b.txt", "héllo\n")
    write_json(tmp_path / "c.json", {"x": [1, 2]})
    fig = plt.figure()
    fig.add_subplot().plot([0, 1])
    save_figure(fig, tmp_path / "d.png")
    save_torch({"w": torch.ones(2)}, tmp_path / "e.pt")
    assert (tmp_path / "a" / "b.txt").read_text(encoding="utf-8") == "héllo\n"
    assert (tmp_path / "c.json").read_text() == '{\n  "x": [\n    1,\n    2\n  ]\n}\n'
    assert (tmp_path / "d.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert torch.equal(torch.load(tmp_path / "e.pt")["w"], torch.ones(2))
    assert leftovers(tmp_path) == [] and leftovers(tmp_path / "a") == []
    assert not plt.fignum_exists(fig.number)  # closed


@pytest.mark.parametrize(
    "failing_write",
    [
        lambda path: write_json(path, {"bad": object()}),  # not serialisable
        lambda path: save_torch(lambda: 0, path),  # a lambda cannot be pickled
        lambda path: save_figure(_broken_figure(), path),  # savefig raises
    ],
)
def test_a_failed_write_keeps_the_old_file_and_leaves_nothing(tmp_path, failing_write):
    target = tmp_path / "out.bin"
    target.write_text("old")
    with pytest.raises(Exception):  # noqa: B017 - each writer fails in its own way
        failing_write(target)
    assert target.read_text() == "old"
    assert leftovers(tmp_path) == []


def test_an_exception_inside_the_block_discards_the_temporary_file(tmp_path):
    with pytest.raises(KeyboardInterrupt), atomic_path(tmp_path / "x.json") as temporary:
        temporary.write_text(json.dumps({"half": "written"}))
        raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []


def _broken_figure():
    fig = plt.figure()

    def savefig(*args, **kwargs):
        raise OSError("disk full")

    fig.savefig = savefig
    return fig


WRITERS = {
    "write_text": lambda path: write_text(path, "text\n"),
    "write_json": lambda path: write_json(path, [1]),
    "save_torch": lambda path: save_torch({"w": torch.ones(1)}, path),
    "save_figure": lambda path: save_figure(plt.figure(), path),
}


@pytest.fixture()
def umask():
    """``umask(mask)`` sets the process's umask for the test; the old one is restored after."""
    old = os.umask(0o022)
    os.umask(old)
    yield os.umask
    os.umask(old)


def mode(path):
    return stat.S_IMODE(path.stat().st_mode)


@pytest.mark.parametrize("writer", sorted(WRITERS))
@pytest.mark.parametrize("mask", [0o022, 0o002, 0o077], ids=oct)
def test_a_new_file_has_the_permissions_the_umask_gives(tmp_path, umask, writer, mask):
    umask(mask)
    target = tmp_path / "out.png"
    WRITERS[writer](target)
    assert mode(target) == 0o666 & ~mask  # what open() gives; mkstemp's 0o600 ignored the umask


def test_an_overwritten_file_keeps_its_mode(tmp_path, umask):
    umask(0o077)
    target = tmp_path / "door.urdf"
    target.write_text("old")
    for permissions in (0o644, 0o640, 0o444):  # read-only too: the rename replaces it
        target.chmod(permissions)
        write_text(target, f"new {permissions:o}")
        assert mode(target) == permissions
        assert target.read_text() == f"new {permissions:o}"
    assert leftovers(tmp_path) == []


def test_a_umask_without_owner_write_still_writes(tmp_path, umask):
    umask(0o277)
    write_text(tmp_path / "x.txt", "readable")
    assert (tmp_path / "x.txt").read_text() == "readable" and mode(tmp_path / "x.txt") == 0o400


def test_a_failed_write_names_the_target_not_the_temporary_file(tmp_path):
    target = tmp_path / "door.urdf"
    target.mkdir()  # the rename onto a folder fails
    with pytest.raises(IsADirectoryError) as caught:
        write_text(target, "text")
    assert caught.value.filename == str(target) and caught.value.filename2 is None
    assert str(caught.value) == f"[Errno {errno.EISDIR}] Is a directory: '{target}'"
    assert leftovers(tmp_path) == []
