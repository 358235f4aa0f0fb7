"""Property-based test of the command line: generated configurations and command lines.

Whatever the input, valid or not, ``spinstab`` must answer with exit status
0 (an answer), 2 (bad input, one line naming the option or key) or 3
(numerical trouble, its cause), never a traceback; a successful answer
prints no NaN or infinity as a result; a refused command leaves no output
file or folder behind.

The default run draws a bounded number of examples (``DEFAULT_EXAMPLES``,
well within 60 s); ``pytest -m exhaustive tests/test_cli_properties.py``
draws ``EXHAUSTIVE_EXAMPLES``. The CLI runs in-process (``spinstab.cli.main``).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import re
import shutil
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from spinstab.cli import main

DEFAULT_EXAMPLES = 60
EXHAUSTIVE_EXAMPLES = 3000

# -- configurations -----------------------------------------------------------

BAD_NUMBERS = st.sampled_from([0.0, -1.0, float("nan"), float("inf"), "x", True, [1.0]])


def maybe_bad(good, one_in=25):
    """Mostly ``good``; one draw in ``one_in`` an invalid value."""
    return st.one_of(*([good] * (one_in - 1)), BAD_NUMBERS)


def fnum(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def rod(kind, azimuth):
    common = {
        "kind": st.just(kind),
        "length": maybe_bad(fnum(1.0, 6.0)),
        "mass_per_length": maybe_bad(fnum(0.1, 2.0)),
        "bending_stiffness": maybe_bad(fnum(50.0, 2000.0)),
        "root": fnum(0.3, 1.0),
        "tip_mass": st.one_of(st.just(0.0), fnum(0.0, 2.0)),
        "damping": st.one_of(st.just(0.0), fnum(0.0, 0.05)),
    }
    if kind == "radial":
        common["azimuth_deg"] = st.just(azimuth)
    else:
        common["direction"] = st.just(azimuth)
    return st.fixed_dictionaries(common)


@st.composite
def configurations(draw):
    """A system description as a dict (occasionally invalid), or raw text that is not TOML."""
    if draw(st.integers(0, 19)) == 0:
        return draw(st.sampled_from(["spin_rate = ", "[body\nmass = 1", "\x00\x01", "spin_rate = 1.0\n"]))
    i1 = draw(fnum(100.0, 400.0))
    i3 = draw(fnum(100.0, 500.0))
    data = {"spin_rate": draw(maybe_bad(fnum(0.3, 3.0))),
            "body": {"mass": draw(maybe_bad(fnum(50.0, 500.0))),
                     "inertia": draw(st.sampled_from([[i1, i1, i3]] * 4 + [[i1, i1 * 1.1, i3]] * 3
                                                     + [[i1, i1, 3 * i1], [i1, i1]]))}}
    shape = draw(st.sampled_from(["none", "pair", "axial", "mixed"]))
    rods = []
    if shape in ("pair", "mixed"):
        r = draw(rod("radial", 0.0))
        rods += [r, {**r, "azimuth_deg": 180.0}]
    if shape in ("axial", "mixed"):
        a = draw(rod("axial", "+3"))
        rods += [a, {**a, "direction": "-3"}] if draw(st.booleans()) else [a]
    if rods:
        data["rods"] = rods
    if draw(st.integers(0, 3)) == 0:
        data["rotors"] = [{"momentum": draw(maybe_bad(fnum(-50.0, 50.0)))}]
    if draw(st.integers(0, 15)) == 0:
        data["spin_rte"] = 1.0  # a typo
    return data


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, float) and math.isnan(v):
        return "nan"
    if isinstance(v, float) and math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return repr(v)


def to_toml(data) -> str:
    if isinstance(data, str):
        return data
    lines = [f"{k} = {toml_value(v)}" for k, v in data.items() if not isinstance(v, (dict, list)) or
             (isinstance(v, list) and v and not isinstance(v[0], dict))]
    lines += ["[body]"] + [f"{k} = {toml_value(v)}" for k, v in data["body"].items()]
    for group in ("rotors", "rods"):
        for item in data.get(group, []):
            lines += [f"[[{group}]]"] + [f"{k} = {toml_value(v)}" for k, v in item.items()]
    return "\n".join(lines) + "\n"


# -- command lines --------------------------------------------------------------

NUMBER_TEXT = st.one_of(st.sampled_from(["0", "-1", "inf", "nan", "1e9", "x", "-5"]),
                        fnum(0.05, 5.0).map(lambda v: f"{v:.4g}"))
POINTS = st.sampled_from(["3", "4", "5"] * 3 + ["2", "-5", "0", "1", "1000000000", "3.5"])
PLOT = st.sampled_from([None] * 4 + ["p.png", "sub/p.svg"] * 2 + ["p.xyz", "p", "afile/p.png"])


@st.composite
def command_lines(draw):
    """(argv without the config, output paths relative to the work folder)."""
    cmd = draw(st.sampled_from(["check", "stability", "frequencies", "limit", "campbell", "convergence",
                                "report-bad-out", "figures-bad-out", "simulate-bad"]))
    outputs = []
    if cmd == "check":
        argv = ["check"] + (["--json"] if draw(st.booleans()) else [])
    elif cmd in ("stability", "frequencies"):
        argv = [cmd]
        if draw(st.booleans()):
            argv += ["--method", "modal", "--modes", draw(st.sampled_from(["1", "2", "3", "0", "65", "300"]))]
        elif draw(st.integers(0, 5)) == 0:
            argv += ["--modes", "2"]  # without --method modal: refused
        if cmd == "frequencies" and draw(st.booleans()):
            argv += ["--max-frequency", draw(NUMBER_TEXT)]
    elif cmd == "limit":
        path, lo, hi = draw(st.sampled_from(
            [("spin_rate", "0.3", "2")] * 3 + [("body.inertia[2]", "100", "600")] * 3
            + [("rods[*].bending_stiffness", "50", "1000"), ("rods[radial].length", "1", "6"),
               ("rods[axial].tip_mass", "0", "2"), ("body.mass", "50", "500"), ("rods[9].length", "1", "2"),
               ("nonsense", "1", "2"), ("spin_rate", "2", "1"), ("spin_rate", "inf", "1")]))
        argv = ["limit", "--vary", path, "--range", lo, hi, "--points", draw(POINTS)]
        if draw(st.integers(0, 3)) == 0:
            argv += ["--method", "modal", "--modes", "2"]
    elif cmd == "campbell":
        argv = ["campbell", "--range", *draw(st.sampled_from([("0.5", "1.5"), ("1", "0.5"), ("0", "1"),
                                                              ("0.5", "inf")])),
                "--points", draw(POINTS)]
        plot = draw(PLOT)
        if plot:
            argv += ["--plot", plot]
            outputs.append(plot)
    elif cmd == "convergence":
        argv = ["convergence", "--modes", draw(st.sampled_from(["1..2", "1,3"] * 3 + ["0..2", "1..1000", "x"])),
                "--basis", draw(st.sampled_from(["cantilever", "rotating"]))]
        plot = draw(PLOT)
        if plot:
            argv += ["--plot", plot]
            outputs.append(plot)
    elif cmd == "report-bad-out":  # only refusals: a full report would take minutes
        out = draw(st.sampled_from(["afile", "afile/sub", "/proc/spinstab-x"]))
        argv = ["report", "--out", out, "--quick"]
        outputs.append(out)
    elif cmd == "simulate-bad":  # only refusals: a simulation takes seconds to minutes
        bad = draw(st.sampled_from([["--duration", "1e9", "--step", "0.01"], ["--duration", "inf"],
                                    ["--duration", "-1"], ["--elements", "0"], ["--step", "nan"],
                                    ["--perturbation", "0.5"], ["--plot", "r.xyz"], ["--plot", "afile/r.png"]]))
        argv = ["simulate", *bad]
        outputs += [a for a in bad if a.endswith(".png") or a.endswith(".xyz")]
    else:
        argv = ["figures", "--out", draw(st.sampled_from(["afile", "afile/sub", "/proc/spinstab-x"]))]
        outputs.append(argv[-1])
    if draw(st.booleans()) and cmd not in ("check", "report-bad-out", "figures-bad-out", "simulate-bad"):
        argv.append("--json")
    return argv, outputs


RESULT_NAN = re.compile(r"(?<![A-Za-z])(nan|inf|-inf|infinity)(?![A-Za-z])", re.IGNORECASE)


def _finite(obj) -> bool:
    if isinstance(obj, float):
        return math.isfinite(obj)
    if isinstance(obj, dict):
        return all(_finite(v) for v in obj.values())
    if isinstance(obj, list):
        return all(_finite(v) for v in obj)
    return True


def run_in(folder: Path, config_text: str, argv, outputs):
    cfg = folder / "craft.toml"
    cfg.write_text(config_text)
    (folder / "afile").write_text("an existing file")
    before = {p.relative_to(folder) for p in folder.rglob("*")}
    if argv[0] in ("figures",):
        full = argv
    else:
        full = [argv[0], str(cfg), *argv[1:]]
    full = [str(folder / a) if a in outputs and not a.startswith("/") else a for a in full]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(full)
        except SystemExit as exc:  # not expected: main returns the status
            code = ("SystemExit", exc.code)
    after = {p.relative_to(folder) for p in folder.rglob("*")}
    return code, out.getvalue(), err.getvalue(), before, after


def check_answer(config, argv_outputs):
    argv, outputs = argv_outputs
    folder = Path(tempfile.mkdtemp(prefix="spinstab-prop-"))
    try:
        code, out, err, before, after = run_in(folder, to_toml(config), argv, outputs)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    where = f"argv={argv}\nconfig={to_toml(config)!r}\nstderr={err[-2000:]}"
    assert code in (0, 2, 3), where
    assert "Traceback" not in err, where
    if argv[0] == "simulate":
        assert code == 2, where  # the generator draws only refusals of simulate
    if code == 0:
        if "--json" in argv:
            for line in out.splitlines():
                assert _finite(json.loads(line)), where + f"\nstdout={out[:2000]}"
        else:
            assert not RESULT_NAN.search(out), where + f"\nstdout={out[:2000]}"
    else:
        assert err.strip(), where  # a refusal says why
        assert after == before, where + f"\nleft behind: {sorted(map(str, after - before))}"


PROFILE = dict(deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow,
                                                                       HealthCheck.data_too_large])


#: A valid craft (two radial booms with tip masses, an axial boom, a wheel) for the explicit
#: examples: the generator's search favours refusals, these make sure answers are checked too.
VALID = {"spin_rate": 1.2, "body": {"mass": 300.0, "inertia": [250.0, 260.0, 320.0]},
         "rotors": [{"momentum": 5.0}],
         "rods": [{"kind": "radial", "length": 4.0, "mass_per_length": 0.4, "bending_stiffness": 300.0,
                   "root": 0.8, "tip_mass": 0.5, "azimuth_deg": 0.0, "damping": 0.01},
                  {"kind": "radial", "length": 4.0, "mass_per_length": 0.4, "bending_stiffness": 300.0,
                   "root": 0.8, "tip_mass": 0.5, "azimuth_deg": 180.0, "damping": 0.01},
                  {"kind": "axial", "length": 2.0, "mass_per_length": 0.5, "bending_stiffness": 800.0,
                   "root": 0.9, "direction": "+3", "tip_mass": 0.2}]}
VALID_LINES = [
    (["check"], []), (["check", "--json"], []),
    (["stability", "--json"], []), (["stability", "--method", "modal", "--modes", "3"], []),
    (["frequencies"], []), (["frequencies", "--method", "modal", "--modes", "2", "--json"], []),
    (["limit", "--vary", "body.inertia[2]", "--range", "100", "500", "--points", "5"], []),
    (["limit", "--vary", "rods[radial].bending_stiffness", "--range", "50", "1000", "--points", "4",
      "--json"], []),
    (["campbell", "--range", "0.5", "1.5", "--points", "3", "--plot", "sub/p.png"], ["sub/p.png"]),
    (["convergence", "--modes", "1..2", "--basis", "cantilever", "--plot", "c.svg"], ["c.svg"]),
    (["campbell", "--range", "0.5", "1.5", "--points", "3", "--plot", "p.xyz"], ["p.xyz"]),
    (["limit", "--vary", "spin_rate", "--range", "0.3", "2", "--points", "0"], []),
]


def _with_examples(test):
    for line in VALID_LINES:
        test = example(config=VALID, argv_outputs=line)(test)
    return test


@settings(max_examples=DEFAULT_EXAMPLES, **PROFILE)
@_with_examples
@given(config=configurations(), argv_outputs=command_lines())
def test_every_command_line_is_answered_cleanly(config, argv_outputs):
    check_answer(config, argv_outputs)


@pytest.mark.exhaustive
@settings(max_examples=EXHAUSTIVE_EXAMPLES, **{**PROFILE, "derandomize": False})
@given(config=configurations(), argv_outputs=command_lines())
def test_every_command_line_is_answered_cleanly_exhaustive(config, argv_outputs):
    check_answer(config, argv_outputs)


@pytest.mark.parametrize("line", VALID_LINES[:-2], ids=lambda line: " ".join(line[0][:2]))
def test_the_explicit_examples_are_answers_with_their_files(line):
    """The explicit examples above are answers (exit 0) that write their output files."""
    argv, outputs = line
    folder = Path(tempfile.mkdtemp(prefix="spinstab-prop-"))
    try:
        code, out, err, before, after = run_in(folder, to_toml(VALID), argv, outputs)
        assert code == 0, err
        for o in outputs:
            assert (folder / o).stat().st_size > 0
    finally:
        shutil.rmtree(folder, ignore_errors=True)
