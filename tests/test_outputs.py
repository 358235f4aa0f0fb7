"""Output paths: checked before any computation, created only once the inputs are valid."""

import pytest

from spinstab.cli import main
from spinstab.errors import ConfigError
from spinstab.outputs import check_output_dir, check_output_file

from test_cli_inputs import CRAFT

BAD = """
spin_rate = -1.0
[body]
mass = 1.0
inertia = [1.0, 1.0, 1.0]
"""


def test_existing_file_where_a_folder_is_needed_is_refused(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    with pytest.raises(ConfigError, match="existing file"):
        check_output_dir(f)


def test_proc_is_refused_with_the_path():
    with pytest.raises(ConfigError, match="/proc"):
        check_output_dir("/proc/spinstab-report")


def test_folder_under_a_file_is_refused(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    with pytest.raises(ConfigError, match="is a file"):
        check_output_dir(f / "sub" / "dir")
    with pytest.raises(ConfigError, match="is a file"):
        check_output_file(f / "plot.png")


def test_missing_folder_is_accepted_and_not_created(tmp_path):
    target = tmp_path / "a" / "b" / "c"
    assert check_output_dir(target) == target
    assert check_output_file(target / "p.png") == target / "p.png"
    assert not (tmp_path / "a").exists()
    assert [p.name for p in tmp_path.iterdir()] == []  # the write probe left nothing behind


@pytest.mark.parametrize("name", ["c.xyz", "plot", "c.PNGX"])
def test_unsupported_figure_format_is_refused(tmp_path, name):
    with pytest.raises(ConfigError, match="format|extension"):
        check_output_file(tmp_path / name)


def test_folder_where_a_file_is_needed_is_refused(tmp_path):
    (tmp_path / "d.png").mkdir()
    with pytest.raises(ConfigError, match="is a folder"):
        check_output_file(tmp_path / "d.png")


@pytest.mark.parametrize("cmd", ["report", "figures"])
def test_out_naming_an_existing_file_exits_2(write_toml, tmp_path, capsys, cmd):
    f = tmp_path / "afile"
    f.write_text("x")
    argv = (["report", str(write_toml(CRAFT))] if cmd == "report" else ["figures"]) + ["--out", str(f)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert str(f) in err and "Traceback" not in err


@pytest.mark.parametrize("cmd", ["report", "figures"])
def test_out_under_proc_exits_2(write_toml, capsys, cmd):
    argv = (["report", str(write_toml(CRAFT))] if cmd == "report" else ["figures"]) + ["--out", "/proc/x/y"]
    assert main(argv) == 2
    assert "/proc" in capsys.readouterr().err


def test_report_with_an_invalid_configuration_creates_no_folder(write_toml, tmp_path, capsys):
    out = tmp_path / "report"
    assert main(["report", str(write_toml(CRAFT, "ok.toml")), str(write_toml(BAD, "bad.toml")),
                 "--out", str(out)]) == 2
    assert "spin_rate" in capsys.readouterr().err
    assert not out.exists()


def test_campbell_plot_with_unsupported_extension_exits_2_before_computing(write_toml, tmp_path, capsys,
                                                                        monkeypatch):
    import spinstab.impedance as imp

    def boom(*a, **k):
        raise AssertionError("computed before the output path was checked")

    monkeypatch.setattr(imp, "campbell", boom)
    assert main(["campbell", str(write_toml(CRAFT)), "--range", "0.5", "1", "--plot",
                 str(tmp_path / "c.xyz")]) == 2
    assert "c.xyz" in capsys.readouterr().err


def test_campbell_plot_into_a_missing_folder_creates_it(write_toml, tmp_path, capsys):
    png = tmp_path / "new" / "sub" / "c.png"
    assert main(["campbell", str(write_toml(CRAFT)), "--range", "0.5", "0.8", "--points", "3",
                 "--plot", str(png)]) == 0
    assert png.stat().st_size > 0


def test_campbell_with_a_bad_configuration_creates_no_plot_folder(write_toml, tmp_path, capsys):
    png = tmp_path / "new" / "c.png"
    assert main(["campbell", str(write_toml(BAD)), "--range", "0.5", "0.8", "--plot", str(png)]) == 2
    assert not (tmp_path / "new").exists()


def test_convergence_plot_into_a_missing_folder_creates_it(write_toml, tmp_path, capsys):
    png = tmp_path / "conv" / "c.png"
    assert main(["convergence", str(write_toml(CRAFT)), "--modes", "1,2", "--basis", "cantilever",
                 "--plot", str(png)]) == 0
    assert png.stat().st_size > 0
