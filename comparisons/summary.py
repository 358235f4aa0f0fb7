"""The answer first: a case's verdict, margins, limits and truncation story in one dictionary.

:func:`case_summary` computes, for one system and the parameter ranges a
report scans, what a reviewer reads first:

* the exact verdict and margin (smallest eigenvalue of Kulla's K, kg m^2),
  beside the rigid-body margin (every rod rigid) and the fraction of the
  margin the booms add as rigid lines that their bending gives back;
* every critical value of the exact model in each scanned range, with its
  headroom from the nominal value (signed %: positive when the limit lies
  above the nominal value);
* for each truncated (modal) model named in the comparison, its verdict at
  the nominal point and its *falsely stable intervals* over each scanned
  parameter: where it says stable and the exact model does not;
* the exudyn verdicts (from the comparison's multibody entries);
* a one-line conclusion.

Everything is computed directly from the system with the models' public
APIs (:func:`spinstab.impedance.stability`,
:func:`spinstab.impedance.critical_values`, :class:`spinstab.modal.ModalModel`,
:func:`spinstab.modal.critical_values`); the comparison result is read only
through its entries (``method``, ``label``, ``quantity``, ``value``,
``reference``, ``verdict``), so the summary does not depend on how the
harness computes them.
"""

from __future__ import annotations

import re

from ..limits import complement_intervals, intersect_intervals
from ..paths import get_parameter, set_parameter
from ..results import growth_classes

#: Factor applied to every rod's bending stiffness for the rigid-body margin.
RIGID_FACTOR = 1e12
_MODAL_LABEL = re.compile(r"^modal N=(\d+) (\w+)$")

_NAMES = {
    "spin_rate": ("spin rate W", "rad/s"),
    "body.mass": ("hub mass", "kg"),
    "body.inertia[0]": ("hub I1", "kg m^2"),
    "body.inertia[1]": ("hub I2", "kg m^2"),
    "body.inertia[2]": ("hub I3", "kg m^2"),
}
_ROD_FIELDS = {
    "bending_stiffness": ("EI", "N m^2"), "length": ("length", "m"), "mass_per_length": ("mu", "kg/m"),
    "tip_mass": ("tip mass", "kg"), "damping": ("damping", "s"), "root": ("root", "m"),
    "height": ("height", "m"), "azimuth_deg": ("azimuth", "deg"),
}


def parameter_name(path: str, unit: bool = True) -> str:
    """A parameter path as a reader's name with its unit.

    Parameters
    ----------
    path : str
        A spinstab parameter path, e.g. ``"spin_rate"``, ``"body.inertia[2]"``,
        ``"rods[*].bending_stiffness"``, ``"rotors[0].momentum"``.
    unit : bool
        Append the SI unit in brackets.

    Returns
    -------
    str
        E.g. ``"spin rate W [rad/s]"``, ``"hub I3 [kg m^2]"``, ``"boom EI [N m^2]"``
        (every rod), ``"rod 1 EI [N m^2]"``; an unknown path is returned as is.
    """
    name, u = _NAMES.get(path, (None, None))
    if name is None:
        m = re.fullmatch(r"rods\[(\*|\d+)\]\.(\w+)", path)
        r = re.fullmatch(r"rotors\[(\*|\d+)\]\.momentum", path)
        if m and m.group(2) in _ROD_FIELDS:
            field, u = _ROD_FIELDS[m.group(2)]
            name = f"boom {field}" if m.group(1) == "*" else f"rod {m.group(1)} {field}"
        elif r:
            name, u = ("rotor momentum h" if r.group(1) == "*" else f"rotor {r.group(1)} momentum h"), "N m s"
        else:
            return path
    return f"{name} [{u}]" if unit else name


def parameter_unit(path: str) -> str:
    """The SI unit of a parameter path ("" when unknown)."""
    full = parameter_name(path)
    return full[full.rfind("[") + 1:-1] if full.endswith("]") and full != path else ""


def scanned_ranges(settings: dict) -> list:
    """The parameter ranges a report scans: critical path, stability-map axes, Campbell path.

    Parameters
    ----------
    settings : dict
        A case's ``[compare]`` settings (:func:`~.cases.default_settings` form).

    Returns
    -------
    list of dict
        ``{"path", "lo", "hi", "points"}``, one per distinct path, the
        critical path's range first (the first setting naming a path gives
        its range).
    """
    out, seen = [], set()
    cands = [settings.get("critical")]
    mp = settings.get("map") or {}
    cands += [mp.get("x"), mp.get("y"), settings.get("campbell")]
    for c in cands:
        if not c or c["path"] in seen:
            continue
        seen.add(c["path"])
        out.append({"path": c["path"], "lo": float(c["lo"]), "hi": float(c["hi"]),
                    "points": int(c.get("points", 41))})
    return out


def rigid_system(system):
    """The same craft with every rod rigid (bending stiffness x :data:`RIGID_FACTOR`)."""
    out = system
    for i, rod in enumerate(system.rods):
        out = set_parameter(out, f"rods[{i}].bending_stiffness", rod.bending_stiffness * RIGID_FACTOR)
    return out


def modal_labels(result) -> list:
    """The truncated models of a comparison: ``[(label, modes, basis)]`` in entry order."""
    out, seen = [], set()
    for e in getattr(result, "entries", []) if result is not None else []:
        m = _MODAL_LABEL.match(str(getattr(e, "label", "")))
        if getattr(e, "method", "") == "modal" and m and e.label not in seen:
            seen.add(e.label)
            out.append((e.label, int(m.group(1)), m.group(2)))
    return out


def _pct(x, x0):
    return None if x0 == 0 or x is None else 100.0 * (x - x0) / abs(x0)


def _err(err) -> str:
    return f"{type(err).__name__}: {err}"


def case_summary(system, settings: dict, result=None, modal=None) -> dict:
    """The answer of one case (see the module docstring).

    Parameters
    ----------
    system : System
        The nominal craft.
    settings : dict
        The case's ``[compare]`` settings (the ranges scanned: :func:`scanned_ranges`).
    result : ComparisonResult, optional
        The comparison; its modal labels select the truncated models and its
        multibody entries give the exudyn verdicts.
    modal : sequence of (modes, basis), optional
        The truncated models when no ``result`` is given.

    Returns
    -------
    dict
        ``stable`` (bool, or None when the exact model failed), ``margin`` and
        ``rigid_margin`` (kg m^2), ``hub_margin`` (kg m^2, the hub and rotors
        without rods), ``give_back`` (fraction of the margin the rigid booms
        add, ``rigid_margin - hub_margin``, that bending gives back; None
        when rigid booms add none), ``critical``
        (``[{"parameter", "value", "headroom"}]``, headroom in signed % of the
        nominal value, ``"nominal"``, ``"unit"``), ``false_stability``
        (``[{"label", "parameter", "stable", "intervals": [[lo, hi], ...],
        "percent": [[lo %, hi %], ...]}]``, intervals in the parameter's SI
        unit, percent of the nominal value; an interval open to the end of the
        scanned range ends at that range's end), ``multibody``
        (``[{"label", "at", "stable", "exact", "verdict", "frequency",
        "growth_rate"}]``), ``scanned`` (the ranges), ``errors`` (messages of
        failed computations), ``conclusion`` (str).
    """
    from .. import impedance, modal as modal_pkg

    errors = []
    out = {"stable": None, "margin": None, "rigid_margin": None, "hub_margin": None, "give_back": None,
           "critical": [], "false_stability": [], "multibody": [], "scanned": scanned_ranges(settings),
           "errors": errors, "failed_points": 0, "conclusion": ""}
    try:
        st = impedance.stability(system)
        out["stable"], out["margin"] = bool(st.stable), float(st.margin)
    except Exception as err:  # the summary says that the answer is missing, and why
        errors.append(f"exact stability: {_err(err)}")
    try:
        out["rigid_margin"] = float(impedance.stability(rigid_system(system)).margin)
        if system.rods:
            out["hub_margin"] = float(impedance.stability(system.replace(rods=())).margin)
            added = out["rigid_margin"] - out["hub_margin"]
            # only where the rigid booms add margin (radial booms; axial booms take it away)
            if out["margin"] is not None and added > 1e-12 * max(abs(out["rigid_margin"]), 1.0):
                out["give_back"] = (out["rigid_margin"] - out["margin"]) / added
    except Exception as err:
        errors.append(f"rigid-body margin: {_err(err)}")

    labels = modal_labels(result) if result is not None else [(f"modal N={n} {b}", n, b) for n, b in (modal or ())]
    exact_unstable = {}
    for rng in out["scanned"]:
        path, lo, hi = rng["path"], rng["lo"], rng["hi"]
        x0 = get_parameter(system, path)
        try:
            lim = impedance.critical_values(system, path, lo, hi, points=max(rng["points"], 41))
        except Exception as err:
            errors.append(f"exact critical values of {path}: {_err(err)}")
            continue
        for c in lim.critical:
            out["critical"].append({"parameter": path, "value": float(c), "headroom": _pct(float(c), x0),
                                    "nominal": float(x0), "unit": parameter_unit(path)})
        exact_unstable[path] = complement_intervals([list(map(float, i)) for i in lim.stable_intervals], lo, hi)
    for label, n, basis in labels:
        verdict = None
        try:
            verdict = bool(modal_pkg.ModalModel(system, n, basis).stability().stable)
        except Exception as err:
            errors.append(f"{label} stability: {_err(err)}")
        for rng in out["scanned"]:
            path = rng["path"]
            if path not in exact_unstable:
                continue
            x0 = get_parameter(system, path)
            try:
                res = modal_pkg.critical_values(system, path, rng["lo"], rng["hi"], n, basis,
                                                samples=max(rng["points"], 41))
            except Exception as err:
                errors.append(f"{label} critical values of {path}: {_err(err)}")
                continue
            ints = intersect_intervals([list(map(float, i)) for i in res.stable_intervals], exact_unstable[path])
            out["false_stability"].append({
                "label": label, "parameter": path, "stable": verdict, "intervals": ints,
                "percent": [[_pct(a, x0), _pct(b, x0)] for a, b in ints], "nominal": float(x0),
                "unit": parameter_unit(path), "critical": [float(c) for c in res.critical]})
    out["multibody"] = multibody_summary(result)
    out["conclusion"] = conclusion(out)
    return out


def multibody_summary(result) -> list:
    """The exudyn verdicts of a comparison, one per run (from its multibody entries).

    Returns
    -------
    list of dict
        ``{"label", "at", "stable" (True, False or None: undecided/failed),
        "exact" (the exact verdict there), "verdict" (the entry's), "frequency"
        (rad/s, signed), "growth_rate" (1/s), "note", "exact_frequency" (rad/s),
        "exact_growth_rate" (1/s), "frequency_verdict", "neutral"}``. ``neutral``: the
        exact nutation there is neutral (|Re s| < NEUTRAL_FLOOR |s|, an undamped craft),
        so no record length decides decay or growth: only the frequency is checked.
    """
    runs = {}
    for e in getattr(result, "entries", []) if result is not None else []:
        if getattr(e, "method", "") != "multibody":
            continue
        at = getattr(e, "at", "") or ""
        r = runs.setdefault(at, {"label": e.label, "at": at, "stable": None, "exact": None, "verdict": None,
                                 "frequency": None, "growth_rate": None, "note": "", "exact_frequency": None,
                                 "exact_growth_rate": None, "frequency_verdict": None, "neutral": False})
        if e.quantity == "stable":
            r.update(stable=None if e.value is None else bool(e.value),
                     exact=None if e.reference is None else bool(e.reference), verdict=e.verdict, label=e.label)
        elif e.quantity == "nutation" and e.component == "frequency":
            r["frequency"], r["exact_frequency"], r["frequency_verdict"] = e.value, e.reference, e.verdict
        elif e.quantity == "nutation" and e.component == "growth rate":
            r["growth_rate"], r["exact_growth_rate"] = e.value, e.reference
        if e.verdict == "error" and getattr(e, "note", ""):
            r["note"], r["verdict"] = e.note, "error"
    for r in runs.values():
        g, f = r["exact_growth_rate"], r["exact_frequency"]
        r["neutral"] = bool(g is not None and f is not None and growth_classes([g], [f])[0] == 0)
    return list(runs.values())


def at_text(at: str) -> str:
    """``"body.inertia[2]=162.88"`` -> ``"hub I3 = 162.88 kg m^2"``; "" -> "nominal"."""
    if not at:
        return "nominal"
    path, _, v = at.partition("=")
    u = parameter_unit(path)
    return f"{parameter_name(path, unit=False)} = {v}{(' ' + u) if u else ''}"


def _num(x, unit=""):
    return "-" if x is None else f"{x:.4g}{(' ' + unit) if unit else ''}"


def pair_text(lo: float, hi: float, digits: int = 4) -> str:
    """``"412.24 .. 412.29"``: the fewest significant digits (at least ``digits``) that tell the ends apart."""
    for d in range(digits, 13):
        a, b = f"{lo:.{d}g}", f"{hi:.{d}g}"
        if a != b:
            break
    return f"{a} .. {b}"


def interval_text(lo, hi, path) -> str:
    """``"spin rate W 0.792 .. 3 rad/s"``."""
    u = parameter_unit(path)
    return f"{parameter_name(path, unit=False)} {pair_text(lo, hi)}{(' ' + u) if u else ''}"


def conclusion(s: dict) -> str:
    """One line: the verdict, the margin against the rigid body, the nearest limit, truncation, exudyn."""
    if s["stable"] is None:
        return "NO ANSWER: the exact model failed (" + "; ".join(s["errors"])[:300] + ")"
    parts = [f"{'STABLE' if s['stable'] else 'UNSTABLE'}: margin {s['margin']:.4g} kg m^2"]
    if s["rigid_margin"] is not None:
        parts[0] += f" (rigid body {s['rigid_margin']:.4g}"
        if s["give_back"] is not None:
            parts[0] += f", the booms' bending gives back {100 * s['give_back']:.0f} % of what they add"
        parts[0] += ")"
    crit = [c for c in s["critical"] if c["headroom"] is not None]
    if crit:
        c = min(crit, key=lambda c: abs(c["headroom"]))
        parts.append(f"nearest limit {parameter_name(c['parameter'], unit=False)} = {c['value']:.6g}"
                     f"{(' ' + c['unit']) if c['unit'] else ''} ({c['headroom']:+.1f} % from nominal)")
    else:
        parts.append("no stability limit in the scanned ranges")
    false = [f for f in s["false_stability"] if f["intervals"]]
    if false:
        wrong_now = sorted({f["label"] for f in s["false_stability"] if f["stable"] and not s["stable"]})
        first = s["scanned"][0]["path"] if s["scanned"] else None
        pref = [f for f in false if f["parameter"] == first] or false  # the case's own critical path first
        worst = max(pref, key=lambda f: max(abs(b - a) / max(abs(f["nominal"]), 1e-300) for a, b in f["intervals"]))
        a, b = max(worst["intervals"], key=lambda i: i[1] - i[0])
        text = f"{worst['label']} falsely stable over {interval_text(a, b, worst['parameter'])}"
        if wrong_now:
            text += f"; at nominal {', '.join(wrong_now)} call{'s' if len(wrong_now) == 1 else ''} it stable"
        parts.append(text)
    elif s["false_stability"]:
        parts.append("no truncated model falsely stable in the scanned ranges")
    mb = [m for m in s["multibody"]]
    if mb:
        agree = [m for m in mb if m["stable"] is not None and m["exact"] is not None and m["stable"] == m["exact"]]
        bad = [m for m in mb if m["stable"] is not None and m["exact"] is not None and m["stable"] != m["exact"]]
        und = [m for m in mb if m not in agree and m not in bad]
        neutral = [m for m in und if m["stable"] is None and m["neutral"]]
        t = f"exudyn agrees in {len(agree)} of {len(mb)} runs"
        if bad:
            t = f"exudyn DISAGREES in {len(bad)} of {len(mb)} runs"
        notes = []
        if neutral:
            ok = sum(m["frequency_verdict"] == "pass" for m in neutral)
            notes.append(f"{len(neutral)} undecided where the exact nutation is neutral (no damping: no record "
                         f"length decides decay or growth), frequency passes in {ok} of them")
        if len(und) > len(neutral):
            notes.append(f"{len(und) - len(neutral)} undecided or failed")
        if notes:
            t += " (" + "; ".join(notes) + ")"
        parts.append(t)
    if s.get("failed_points"):
        parts.append(f"{s['failed_points']} figure points failed")
    return "; ".join(parts) + "."


def summary_rows(summary: dict) -> list:
    """The summary as (label, text) rows for the HTML and Markdown writers."""
    s = summary
    rows = [("exact verdict", "no answer (exact model failed)" if s["stable"] is None
             else ("stable" if s["stable"] else "UNSTABLE")),
            ("margin (min eig K)", f"{_num(s['margin'], 'kg m^2')}; rigid body {_num(s['rigid_margin'], 'kg m^2')}"
             + (f"; hub alone {_num(s['hub_margin'], 'kg m^2')}" if s.get("hub_margin") is not None else "")
             + (f"; bending gives back {100 * s['give_back']:.1f} % of the margin the booms add"
                if s.get("give_back") is not None else ""))]
    if s["critical"]:
        rows.append(("critical values", "; ".join(
            f"{parameter_name(c['parameter'], unit=False)} = {c['value']:.8g}{(' ' + c['unit']) if c['unit'] else ''}"
            f" ({c['headroom']:+.2f} % from nominal {c['nominal']:.6g})" for c in s["critical"])))
    else:
        rows.append(("critical values", "none in the scanned ranges: "
                     + ", ".join(interval_text(r["lo"], r["hi"], r["path"]) for r in s["scanned"])))
    by_label = {}
    for f in s["false_stability"]:
        by_label.setdefault(f["label"], []).append(f)
    for label, fs in by_label.items():
        verdict = fs[0]["stable"]
        txt = [f"{'stable' if verdict else 'unstable' if verdict is not None else 'failed'} at nominal"]
        for f in fs:
            if f["intervals"]:
                txt.append("falsely stable over " + ", ".join(
                    f"{interval_text(a, b, f['parameter'])} ({pa:+.1f} % .. {pb:+.1f} %)"
                    for (a, b), (pa, pb) in zip(f["intervals"], f["percent"])))
            else:
                txt.append(f"never falsely stable over {parameter_name(f['parameter'], unit=False)}")
        rows.append((label, "; ".join(txt)))
    for m in s["multibody"]:
        where = at_text(m["at"])
        v = {True: "decaying (stable)", False: "growing (unstable)", None: "undecided/failed"}[m["stable"]]
        ex = {True: "stable", False: "unstable", None: "-"}[m["exact"]]
        neutral = ("; the exact nutation is neutral here (no damping): a record cannot decide decay or growth, "
                   f"the frequency is checked ({m['frequency_verdict']})" if m.get("neutral") and m["stable"] is None
                   else "")
        rows.append((f"exudyn @ {where}", f"{v}; exact {ex}; verdict {m['verdict']}" + neutral
                     + (f"; {m['note'][:200]}" if m["note"] else "")))
    if s.get("failed_points"):
        rows.append(("failed points", f"{s['failed_points']} points of the figures could not be computed "
                                      "(drawn grey, hatched)"))
    for e in s["errors"]:
        rows.append(("FAILED", e))
    return rows


def is_failed(summary: dict) -> bool:
    """True when the exact model could not give the case's answer."""
    return summary["stable"] is None


__all__ = ["case_summary", "parameter_name", "parameter_unit", "scanned_ranges", "rigid_system", "modal_labels",
           "multibody_summary", "conclusion", "summary_rows", "interval_text", "pair_text", "is_failed", "at_text"]
