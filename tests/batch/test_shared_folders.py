"""What a teacher must know about DIR's lock and a renamed upload, said where they look (issue 24,
item 15): the batch's help, its start on a network file system, docs/batch.md."""
from __future__ import annotations

from click.testing import CliRunner

from grader.classroom.store import lock_note, shared_filesystem
from grader.cli import main


def _mounts(tmp_path, *lines):
    path = tmp_path / "mounts"
    path.write_text("".join(line + "\n" for line in lines))
    return path


def test_a_dir_on_nfs_is_said_to_be_locked_only_where_the_mount_locks(tmp_path):
    out = tmp_path / "class results"
    out.mkdir()
    point = str(tmp_path).replace(" ", "\\040")
    mounts = _mounts(tmp_path, "/dev/sda1 / ext4 rw 0 0", f"server:/export {point}/class\\040results nfs4 rw 0 0")
    assert shared_filesystem(out, mounts) == "nfs4"
    said = lock_note(out, mounts)
    assert said.startswith(f"{out} is on a network file system (nfs4): the batch lock (flock)")
    assert "not with -o nolock or local_lock" in said
    assert shared_filesystem(tmp_path, mounts) is None  # the folder above: the local disk
    fuse = _mounts(tmp_path, "/dev/sda1 / ext4 rw 0 0", f"sshfs#h:/ {point} fuse.sshfs rw 0 0")
    assert shared_filesystem(out, fuse) == "fuse.sshfs"
    assert lock_note(out, tmp_path / "no-such-mounts") is None  # not Linux: nothing claimed


def test_the_batch_help_says_what_a_renamed_upload_and_a_shared_dir_do():
    text = " ".join(CliRunner().invoke(main, ["batch", "--help"]).output.split())
    assert "a renamed upload is a new submission" in text
    assert "on a network file system only where the mount's locking works" in text
