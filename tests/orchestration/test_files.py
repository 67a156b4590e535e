"""``orchestration.store.files``: a staged file sits beside its target under a hidden name until it
is committed; a failed write leaves nothing; a folder's clean-up removes what was left."""
import pytest

from orchestration.store import files


def test_the_staged_file_is_hidden_beside_its_target(tmp_path):
    assert files.staged_path(tmp_path / "a.csv") == tmp_path / ".a.csv.tmp"
    assert files.staged_path(tmp_path / "a.csv").match(files.TEMPORARY_GLOB)


def test_commit_replaces_the_target_whole(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("earlier")
    tmp = files.stage_text(target, "later")
    assert target.read_text() == "earlier"          # staging leaves the target alone
    assert files.commit(tmp, target) == target
    assert target.read_text() == "later" and not tmp.exists()


def test_write_text_and_bytes_leave_no_temporary(tmp_path):
    files.write_text(tmp_path / "t.txt", "x = 1\n")
    files.write_bytes(tmp_path / "b.bin", b"\x00\x01")
    assert (tmp_path / "t.txt").read_text() == "x = 1\n"
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.bin", "t.txt"]


def test_commit_all_in_order_and_discard(tmp_path):
    staged = {tmp_path / n: files.stage_text(tmp_path / n, n) for n in ("one", "two")}
    assert files.commit_all(staged) == [tmp_path / "one", tmp_path / "two"]
    assert (tmp_path / "two").read_text() == "two"
    left = {tmp_path / "three": files.stage_text(tmp_path / "three", "3")}
    files.discard(left)
    assert not (tmp_path / ".three.tmp").exists() and not (tmp_path / "three").exists()


def test_a_failed_staged_file_is_removed(tmp_path):
    with pytest.raises(RuntimeError):
        with files.staged_file(tmp_path / "rows.csv") as f:
            f.write("half a row")
            raise RuntimeError("the writer failed")
    assert list(tmp_path.iterdir()) == []
    with files.staged_file(tmp_path / "rows.csv", newline="") as f:
        f.write("a,b\n")
    assert (tmp_path / ".rows.csv.tmp").read_text() == "a,b\n"


def test_remove_temporaries_keeps_the_committed_files(tmp_path):
    files.write_text(tmp_path / "kept.txt", "kept")
    files.stage_text(tmp_path / "lost.txt", "lost")
    files.remove_temporaries(tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["kept.txt"]
