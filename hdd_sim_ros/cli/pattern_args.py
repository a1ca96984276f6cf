"""Disk-pattern flags shared by ``hdd-sim dynamics`` and ``hdd-sim transition``: argparse
types for a pattern ``HEIGHT/DIAMETER/PITCH`` (nm) and a zone ``WEDGE_DEG[:PATTERN]``, and
the ``--set`` overrides they become (the slider loader validates them and names the field)."""
import argparse
import math


def _pattern(text: str) -> dict:
    parts = text.split("/")
    try:
        values = [float(v) for v in parts]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected HEIGHT/DIAMETER/PITCH in nm (e.g. 2/18/25), got {text!r}")
    return {"height_nm": values[0], "island_diameter_nm": values[1], "pitch_nm": values[2]}


def pattern_spec(text: str) -> dict:
    """``--pattern 2/18/25``: islands 2 nm high, 18 nm across, on a 25 nm lattice."""
    return _pattern(text)


def zone_spec(text: str) -> dict:
    """``20:2/18/25`` (a 20 deg zone of that pattern) or ``2:smooth`` / ``2`` (smooth)."""
    wedge, _sep, pattern = text.partition(":")
    try:
        w = float(wedge)
    except ValueError:
        w = float("nan")
    if not math.isfinite(w):
        raise argparse.ArgumentTypeError(f"expected WEDGE_DEG[:HEIGHT/DIAMETER/PITCH | :smooth], got {text!r}")
    zone = {"wedge_deg": w}
    if pattern and pattern != "smooth":
        zone["pattern"] = _pattern(pattern)
    return zone


def add_pattern_arguments(parser) -> None:
    """``--pattern`` and ``--pattern-method`` (they override the design's operating.disk_pattern)."""
    parser.add_argument("--pattern", type=pattern_spec, metavar="H/D/P",
                        help="fly over islands H nm high, D nm across, pitch P nm (operating.disk_pattern)")
    parser.add_argument("--pattern-method", choices=("complete", "taylor", "averaging"),
                        help="effective-gap method of the pattern (default: the design's, else complete)")


def pattern_overrides(args) -> dict:
    """The ``--set``-style overrides of the pattern flags ({} without them)."""
    if args.pattern is None:
        if getattr(args, "pattern_method", None):
            raise ValueError("--pattern-method: needs --pattern (or use --set operating.disk_pattern.method=...)")
        return {}
    pattern = dict(args.pattern)
    if args.pattern_method:
        pattern["method"] = args.pattern_method
    return {"operating.disk_pattern": pattern}
