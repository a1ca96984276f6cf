"""Critical shock against pulse width: the studies of reference Figs. 3.18-3.19, 3.26 and 4.13.

Each study is one ``hdd-sim critical`` sweep (hdd_sim_ros/cli/critical.py: the same
implementation) with its variants on one plot (``--compare``):

* ``models`` (Figs. 3.18/3.19): the four drive models of section 3.3.1, I ``disk``,
  II ``disk_support``, III ``actuator``, IV ``full``, on config/scenarios/opshock_femto.yaml
  without ramps (chapter 3 has none);
* ``tfc`` (Fig. 3.26): the femto slider against its TFC design (config/sliders/
  femto_multidepth_tfc.yaml), on the disk model as the reference (``--drive I``) or the lumped
  drive (``--drive lumped``);
* ``ramps`` (Fig. 4.13): no ramp, rigid and deformable top and bottom ramps.

``--drive lumped`` runs the lumped 2.5-inch drive of config/scenarios/opshock_lumped_femto.yaml
instead of the FE drive (quick; the ``models`` study needs the FE drive). Coarse settings by
default (state them when quoting): a 17 x 17 film, the FE drive's coarse mesh (COARSE_DRIVE),
no near-contact step cut (glide height 0), tolerance 100 G. Writes ``OUT/<study>/``: the
sweep's folder (results store: a rerun resumes), ``critical_shock.png``, ``critical.json``,
and ``<study>.md``, the table and the reference's trends, each stated as holds / does not hold.

Usage::

    .venv/bin/python examples/critical_shock_studies.py --study tfc --drive lumped
        [--pulse-ms 0.5 2] [--tolerance-g 100] [--workers 2] [--out bags/critical_studies]
    .venv/bin/python examples/critical_shock_studies.py --study models --drive I --models I IV
        --pulse-ms 0.2 0.5 1 2 3
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from hdd_sim_ros.cli import critical  # noqa: E402

FE = ROOT / "config/scenarios/opshock_femto.yaml"
LUMPED = ROOT / "config/scenarios/opshock_lumped_femto.yaml"
TFC_SLIDER = ROOT / "config/sliders/femto_multidepth_tfc.yaml"
COARSE_DRIVE = {"drive.disk.n_radial": 3, "drive.disk.n_theta": 16, "drive.reduction.base": 40,
                "drive.reduction.haa": 30, "drive.base.n_length": 10, "drive.base.n_width": 7,
                "drive.haa.n_across": 3}
"""A coarse FE drive (the mesh of test/test_coupled_opshock.py)."""
NO_RAMPS = ["lockstep_clock.participants=[shock_generator, structural_integrator, air_bearing_solver]",
            "structural_integrator.contact_dof=''"]
RAMPS = ["lockstep_clock.participants=[shock_generator, structural_integrator, ramp_contact_monitor, "
         "air_bearing_solver]"]
MODELS = (("I", "disk"), ("II", "disk_support"), ("III", "actuator"), ("IV", "full"))
STUDIES = ("models", "tfc", "ramps")


def _quoted(sets):
    return " ".join(f"--set {json.dumps(s)}" for s in sets)


def study_argv(study, drive="lumped", pulses=(0.5, 2.0), tolerance_g=100.0, workers=None, out="bags/critical_studies",
               grid=17, settle_ms=1.5, models=tuple(name for name, _ in MODELS)):
    """The ``hdd-sim critical`` arguments of a study (module docstring); ``models``: the models study's
    variants (names of MODELS, the first is the base run)."""
    if study == "models" and drive == "lumped":
        raise ValueError("the models study needs the FE drive (--drive I; the lumped drive has no models I-IV)")
    common = [f"air_bearing_solver.grid={grid}"]
    if drive == "lumped":
        scenario = LUMPED
        ramp_dof = "disk_at_ramp"
    else:
        scenario = FE
        ramp_dof = "disk_at_ramp"
        common += ["structural_integrator.drive_model=disk", "air_bearing_solver.glide_height_nm=0",
                   *(f"structural_integrator.{k}={v}" for k, v in COARSE_DRIVE.items())]
    compare = []
    if study == "models":
        by_name = dict(MODELS)
        unknown = [m for m in models if m not in by_name]
        if unknown or not models:
            raise ValueError(f"--models {' '.join(unknown)}: expected some of {', '.join(by_name)}")
        common += NO_RAMPS + [f"structural_integrator.drive_model={by_name[models[0]]}"]
        label = models[0]
        compare = [f"{name}=--set structural_integrator.drive_model={by_name[name]}" for name in models[1:]]
    elif study == "tfc":
        common += NO_RAMPS
        label = "non-TFC"
        compare = [f"TFC={_quoted([f'air_bearing_solver.slider={TFC_SLIDER}'])}"]
    elif study == "ramps":
        label = "no ramp"
        common += NO_RAMPS
        for name in ("rigid", "deformable"):
            compare.append(f"{name} ramp=" + _quoted(RAMPS + [f"structural_integrator.contact_dof={ramp_dof}",
                                                              f"ramp_contact_monitor.top={name}",
                                                              f"ramp_contact_monitor.bottom={name}"]))
    else:
        raise ValueError(f"--study {study!r}: expected one of {', '.join(STUDIES)}")
    argv = [str(scenario), "--pulse-ms", *map(str, pulses), "--sign", "both", "--tolerance-g", str(tolerance_g),
            "--settle-ms", str(settle_ms), "--label", label, "--out", str(Path(out) / study), "--plots"]
    argv += sum((["--set", s] for s in common), [])
    argv += sum((["--compare", c] for c in compare), [])
    if workers:
        argv += ["--workers", str(workers)]
    return argv


def parse_critical(argv):
    parser = argparse.ArgumentParser(prog="hdd-sim critical")
    critical.add_arguments(parser)
    return parser.parse_args(argv)


def _curve(points, label, sign):
    return {p["pulse_ms"]: p for p in points if p["label"] == label and p["sign"] == sign and p["status"] == "ok"}


def trends(result, study):
    """[(statement, holds: bool | None)] of the reference's trends (None: not enough points)."""
    points, tol = result["points"], result["tolerance_g"]
    labels = result["variants"]
    out = []
    for label in labels:
        for sign in ("positive", "negative"):
            c = _curve(points, label, sign)
            xs = sorted(c)
            if len(xs) >= 2:
                rising = all(c[b]["critical_g"] >= c[a]["critical_g"] - tol for a, b in zip(xs, xs[1:]))
                out.append((f"{label}, {sign}: the critical shock rises with pulse width (within {tol:g} G)", rising))
        pos, neg = _curve(points, label, "positive"), _curve(points, label, "negative")
        long = [x for x in pos if x >= 2.0 and x in neg]
        if long:
            out.append((f"{label}: at >= 2 ms the negative critical shock exceeds the positive one",
                        all(neg[x]["critical_g"] > pos[x]["critical_g"] for x in long)))
        short = [x for x in pos if x <= 0.5 and x in neg]
        if short:
            close = all(abs(neg[x]["critical_g"] - pos[x]["critical_g"])
                        <= max(2 * tol, 0.25 * max(neg[x]["critical_g"], pos[x]["critical_g"])) for x in short)
            out.append((f"{label}: at <= 0.5 ms positive and negative are close (within 25 % or 2 tolerances)", close))
    if study == "models" and {"I", "IV"} <= set(labels):
        for sign in ("positive", "negative"):
            one, four = _curve(points, "I", sign), _curve(points, "IV", sign)
            xs = sorted(set(one) & set(four))
            if xs:
                offsets = [one[x]["critical_g"] - four[x]["critical_g"] for x in xs]
                spread = max(offsets) - min(offsets)
                out.append((f"{sign}: model I above model IV at every pulse width (offsets "
                            f"{', '.join(f'{o:.0f}' for o in offsets)} G)", all(o > 0 for o in offsets)))
                out.append((f"{sign}: I - IV roughly constant (spread {spread:.0f} G <= half the mean offset)",
                            spread <= 0.5 * abs(sum(offsets) / len(offsets)) if len(xs) > 1 else None))
    if study == "tfc" and {"TFC", "non-TFC"} <= set(labels):
        tfc, plain = _curve(points, "TFC", "negative"), _curve(points, "non-TFC", "negative")
        xs = sorted(set(tfc) & set(plain))
        if xs:
            out.append(("the TFC design's negative critical shock is below the non-TFC one at every pulse width",
                        all(tfc[x]["critical_g"] < plain[x]["critical_g"] for x in xs)))
    if study == "ramps" and {"rigid ramp", "deformable ramp"} <= set(labels):
        for sign in ("positive", "negative"):
            rigid, deform = _curve(points, "rigid ramp", sign), _curve(points, "deformable ramp", sign)
            xs = [x for x in sorted(set(rigid) & set(deform)) if x >= 1.0]
            if xs:
                out.append((f"{sign}, >= 1 ms: the deformable ramp resists at least the rigid ramp's shock",
                            all(deform[x]["critical_g"] >= rigid[x]["critical_g"] - tol for x in xs)))
    return out


def write_markdown(result, study, path, settings_text):
    from hdd_sim_ros.sweep import table_lines
    lines = [f"### Critical shock, study `{study}`", "", settings_text, "", "```", *table_lines(result["points"]), "```",
             "", f"{result['probes_run']} probes run ({result['probes_from_store']} from the store), "
             f"{result['wall_time_s'] / 60:.1f} min on {result['workers']} workers "
             f"({result['probes_per_hour']:.0f} probes per hour).", "", "Trends of the reference:", ""]
    for text, holds in trends(result, study):
        lines.append(f"- {text}: {'holds' if holds else 'n/a' if holds is None else 'does NOT hold'}")
    Path(path).write_text("\n".join(lines) + "\n")
    return path


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", choices=STUDIES, required=True)
    parser.add_argument("--drive", choices=("lumped", "I"), default="lumped")
    parser.add_argument("--pulse-ms", type=float, nargs="+", default=[0.5, 2.0])
    parser.add_argument("--tolerance-g", type=float, default=100.0)
    parser.add_argument("--settle-ms", type=float, default=1.5)
    parser.add_argument("--grid", type=int, default=17)
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--out", default="bags/critical_studies")
    parser.add_argument("--models", nargs="+", default=[name for name, _ in MODELS],
                        help="the models study's variants (default: I II III IV)")
    args = parser.parse_args(argv)
    try:
        argv = study_argv(args.study, args.drive, args.pulse_ms, args.tolerance_g, args.workers, args.out, args.grid,
                          args.settle_ms, tuple(args.models))
    except ValueError as exc:
        parser.error(str(exc))
    code = critical.main(parse_critical(argv))
    folder = Path(args.out) / args.study
    result = json.loads((folder / "critical.json").read_text())
    settings = (f"Drive {'lumped' if args.drive == 'lumped' else 'FE (coarse mesh), model I unless varied'}, "
                f"femto film {args.grid} x {args.grid}, pulse widths {', '.join(f'{p:g}' for p in args.pulse_ms)} ms, "
                f"both signs, tolerance {args.tolerance_g:g} G, settle {args.settle_ms:g} ms.")
    md = write_markdown(result, args.study, folder / f"{args.study}.md", settings)
    print(Path(md).read_text())
    return code


if __name__ == "__main__":
    sys.exit(main())
