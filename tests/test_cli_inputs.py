"""Bad and edge-case command lines: exit 2 with the option and the reason, never a traceback.

Each test reproduces one invocation of issue 14 that used to crash (exit 1
with a traceback), answer wrongly with exit 0, or exit 3 for bad input.
"""

import json
import os
import subprocess
import sys

import pytest

from spinstab.cli import main

CRAFT = """
name = "four-boom test craft"
spin_rate = 1.0

[body]
mass = 300.0
inertia = [250.0, 250.0, 200.0]

[[rods]]
kind = "radial"
length = 6.0
mass_per_length = 0.3
bending_stiffness = 40.0
root = 0.8
azimuth_deg = 0.0

[[rods]]
kind = "radial"
length = 6.0
mass_per_length = 0.3
bending_stiffness = 40.0
root = 0.8
azimuth_deg = 180.0
"""


@pytest.fixture
def craft(write_toml):
    return str(write_toml(CRAFT))


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, out, err


def test_version_prints_the_package_version(capsys):
    import spinstab

    code, out, _ = run(["--version"], capsys)
    assert code == 0 and out.strip() == f"spinstab {spinstab.__version__}"


@pytest.mark.parametrize("points", ["-5", "0", "1", "1000000000"])
def test_limit_points_outside_the_scan_range_exit_2_at_parsing(craft, capsys, points):
    code, out, err = run(["limit", craft, "--vary", "spin_rate", "--range", "0.3", "1.2",
                          "--points", points], capsys)
    assert code == 2 and "--points" in err and out == ""


def test_limit_with_two_points_finds_the_same_critical_value_as_41(craft, capsys):
    """2 scan points (the smallest accepted) must give the limit 41 points give."""
    values = []
    for points in ("2", "41"):
        code, out, _ = run(["limit", craft, "--vary", "body.inertia[2]", "--range", "100", "400",
                            "--points", points, "--json"], capsys)
        assert code == 0
        values.append(json.loads(out)["critical"])
    assert len(values[1]) >= 1
    assert values[0] == pytest.approx(values[1], rel=1e-9)


def test_modal_limit_points_error_names_the_option(craft, capsys):
    code, _, err = run(["limit", craft, "--vary", "spin_rate", "--range", "0.3", "1.2", "--points", "2",
                        "--method", "modal"], capsys)
    assert code == 2 and "--points" in err and "samples" not in err


@pytest.mark.parametrize("cmd", [["frequencies"], ["campbell", "--range", "0.5", "1"]])
@pytest.mark.parametrize("value", ["inf", "-inf", "nan", "0", "-1"])
def test_max_frequency_not_finite_positive_exits_2_at_parsing(craft, capsys, cmd, value):
    code, out, err = run([cmd[0], craft, *cmd[1:], "--max-frequency", value], capsys)
    assert code == 2 and "--max-frequency" in err and out == ""
    assert "RuntimeWarning" not in err


def test_campbell_points_beyond_the_bound_exit_2(craft, capsys):
    code, _, err = run(["campbell", craft, "--range", "0.5", "1", "--points", "1000000000"], capsys)
    assert code == 2 and "--points" in err


@pytest.mark.parametrize("flag", [["--modes", "3"], ["--basis", "rotating"]])
@pytest.mark.parametrize("cmd", ["stability", "frequencies"])
def test_modal_settings_without_method_modal_are_refused(craft, capsys, cmd, flag):
    code, _, err = run([cmd, craft, *flag], capsys)
    assert code == 2 and flag[0] in err and "--method modal" in err


def test_frequencies_modal_with_200_modes_is_refused_at_once(craft, capsys):
    code, _, err = run(["frequencies", craft, "--method", "modal", "--modes", "200"], capsys)
    assert code == 2 and "--modes" in err and "64" in err


def test_convergence_modes_beyond_the_bound_names_the_bad_count(craft, capsys):
    code, _, err = run(["convergence", craft, "--modes", "1..1000"], capsys)
    assert code == 2 and "1000" in err and "201" not in err


def test_frequency_table_prints_no_negative_zero(craft, capsys):
    code, out, _ = run(["frequencies", craft], capsys)
    assert code == 0 and "-0.000e+00" not in out and "-0.0000e+00" not in out


def test_fmt_signed_drops_the_sign_of_a_rounded_zero():
    from spinstab.cli import fmt_signed

    assert fmt_signed(-0.0, ".3e") == "0.000e+00"
    assert fmt_signed(-1e-20, ".3e") == "-1.000e-20"
    assert fmt_signed(-1e-20, ".3f") == "0.000"
    assert fmt_signed(-0.5, ".3f") == "-0.500"


def test_check_prints_the_whole_centre_of_mass_line(craft, capsys):
    code, out, _ = run(["check", craft], capsys)
    line = next(ln for ln in out.splitlines() if "centre of mass" in ln)
    assert line.rstrip().endswith("from the body's own centre of mass (body axes)")


def test_check_accepts_a_bundled_case_file(capsys):
    from spinstab.comparisons.cases import catalogue_paths

    path = str(catalogue_paths()[0])
    code, out, _ = run(["check", path], capsys)
    assert code == 0 and "valid" in out


def test_config_with_a_utf8_byte_order_mark_is_read(write_toml, capsys, tmp_path):
    plain = write_toml(CRAFT, "plain.toml")
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + CRAFT.encode())
    outs = []
    for path in (plain, bom):
        code, out, _ = run(["check", str(path), "--json"], capsys)
        assert code == 0
        outs.append(json.loads(out))
    assert outs[0] == outs[1]


def test_broken_pipe_ends_quietly(write_toml, tmp_path):
    """`spinstab check ... | head -1`: the reader goes away; no traceback, exit 141."""
    path = str(write_toml(CRAFT))
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    # run outside the checkout: from the repository root `python -m spinstab` would import the
    # source tree, where the model folders are not yet spinstab.* (a non-editable install, as in CI)
    proc = subprocess.Popen([sys.executable, "-m", "spinstab", "check", *([path] * 3000)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, cwd=tmp_path)
    proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read().decode()
    code = proc.wait(timeout=120)
    assert "Traceback" not in err and "BrokenPipeError" not in err
    assert code == 141


def test_command_line_pins_blas_threads_for_itself_and_its_workers_unless_the_user_chose(monkeypatch):
    # small matrices: a multithreaded BLAS only synchronises (spinstab limit on a wire-boom
    # craft: 6.3 s with two threads, 1.9 s with one); the choice reaches the report's workers
    # through the environment, and a user's own setting is left alone
    import numpy as np
    from threadpoolctl import threadpool_info

    from conftest import EXAMPLES
    from spinstab.cli import BLAS_THREAD_VARIABLES, blas_threads_pinned

    np.linalg.solve(np.eye(3), np.ones(3))  # BLAS loaded
    for v in BLAS_THREAD_VARIABLES:
        monkeypatch.delenv(v, raising=False)
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=2):  # as a default BLAS would run on this 2-core machine
        before = [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]
        with blas_threads_pinned():
            assert all(i["num_threads"] == 1 for i in threadpool_info() if i["user_api"] == "blas")
            assert all(os.environ[v] == "1" for v in BLAS_THREAD_VARIABLES)
    for v in BLAS_THREAD_VARIABLES:
        monkeypatch.delenv(v, raising=False)
    assert main(["check", str(EXAMPLES / "dual_spin.toml")]) == 0
    assert all(os.environ[v] == "1" for v in BLAS_THREAD_VARIABLES)  # (what workers inherit)
    for v in BLAS_THREAD_VARIABLES:
        monkeypatch.delenv(v, raising=False)
    monkeypatch.setenv("OMP_NUM_THREADS", "3")
    with blas_threads_pinned():
        assert os.environ["OMP_NUM_THREADS"] == "3" and "OPENBLAS_NUM_THREADS" not in os.environ
    if not any(n > 1 for n in before):
        pytest.skip("this BLAS runs one thread whatever it is told: the pinning was not observable")
