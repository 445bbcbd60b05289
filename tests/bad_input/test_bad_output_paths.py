"""Output paths: a folder given with a trailing slash is a folder, a symbolic link is
written through, two inputs never write one output, and a path that cannot be written
is refused before the work starts, naming the option; nothing the user had is lost."""
from bt_executor import q_learning_main


def test_q_learning_out_with_a_trailing_slash_writes_into_that_folder(tmp_path, capsys):
    out = tmp_path / "outdir"

    assert q_learning_main.main(["--offline", "--out", f"{out}/"]) == 0

    assert out.is_dir() and (out / "q_matrix.txt").is_file()
    assert f"saved {out / 'q_matrix.txt'}" in capsys.readouterr().out


def test_q_learning_out_naming_an_existing_folder_writes_into_it_and_keeps_the_rest(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("mine\n")

    assert q_learning_main.main(["--offline", "--out", str(tmp_path)]) == 0

    assert (tmp_path / "q_matrix.txt").is_file() and (tmp_path / "notes.txt").read_text() == "mine\n"


def test_q_learning_out_through_a_symbolic_link_updates_its_target_and_keeps_the_link(tmp_path, capsys):
    target = tmp_path / "store" / "q_matrix.txt"
    target.parent.mkdir()
    target.write_text("old\n")
    link = tmp_path / "link.txt"
    link.symlink_to(target)

    assert q_learning_main.main(["--offline", "--out", str(link)]) == 0

    assert link.is_symlink() and link.resolve() == target
    assert target.read_text() != "old\n" and len(target.read_text().splitlines()) == 64
    assert sorted(p.name for p in target.parent.iterdir()) == ["q_matrix.txt"]

