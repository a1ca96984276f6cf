"""Import a CML Air design (``rail.dat`` + ``run.dat``) as a :class:`SliderCase`.

File format: ``shared/reference/cml_rail_format.md`` (the spec of this module).

* ``rail.dat``: free-format numbers after a title and a comment line; read as a token
  stream (Fortran ``D`` exponents accepted) except the two last records, the x and y of the
  points of interest, which are one line each.
* ``run.dat``: line-oriented sections behind ``***...***`` banners; each value line follows
  a header line. Values are found by the first word of their header line (``hm(m)``,
  ``p0(pa)``, ``f0(kg)``, ...) inside the named section, not by fixed line numbers. Read as
  latin-1 (CML writes the micro sign in some headers).

Units converted: preload kgf -> N (g = 9.80665 m/s^2), torques uN m -> N m, skew deg -> rad.
Standard air (``use_standard_air`` != 0 in the Additional Parameters block, the default)
replaces p0, mean free path and viscosity by :func:`slider_file.standard_air` at
``temperature``. Slip codes: :data:`SLIP_CODES`; other codes raise ValueError.
Partial contact: ``icmodel`` 0 = off, 1 = Greenwood-Williamson; ``eyoung`` and ``pratio``
are taken as the Young's modulus and Poisson ratio of both surfaces, so the Hertz composite
modulus is E' = E / (2 (1 - nu^2)) (an assumption: CML's manual is not at hand).
"""
from __future__ import annotations

import math
from pathlib import Path

from hdd_sim_ros.units import STANDARD_GRAVITY_M_S2
from hdd_sim_ros.core.airbearing.design.conditions import AirProperties, OperatingConditions
from hdd_sim_ros.core.airbearing.design.geometry import Rail, SliderGeometry, WallProfile
from hdd_sim_ros.core.airbearing.reynolds.interface_forces import InterfaceForces
from hdd_sim_ros.core.airbearing.design.slider_file import NM_PER_UNM, SliderCase, standard_air

SLIP_CODES = {0: "continuum", 1: "first_order", 3: "fukui_kaneko"}
"""CML Reynolds-equation ``imodel`` code -> our slip model name (codes from the CML note)."""

CONTACT_CODES = {0: False, 1: True}
"""CML ``icmodel`` -> asperity contact on (Greenwood-Williamson) / off."""


def _num(tok: str) -> float:
    return float(tok.replace("D", "E").replace("d", "e"))


class _Tokens:
    """Numbers of a free-format file with their line numbers."""

    def __init__(self, lines, where):
        self.items = [(i, t) for i, line in enumerate(lines) for t in line.split()]
        self.pos, self.lines, self.where = 0, lines, where

    def take(self, n: int, what: str) -> list[float]:
        if self.pos + n > len(self.items):
            raise ValueError(f"{self.where}: file ends while reading {what}; the file is truncated")
        chunk = self.items[self.pos:self.pos + n]
        self.pos += n
        try:
            return [_num(t) for _, t in chunk]
        except ValueError:
            raise ValueError(f"{self.where} line {chunk[0][0] + 1}: expected {n} number(s) for {what}, "
                             f"got {' '.join(t for _, t in chunk)!r}") from None

    def rest_lines(self) -> list[str]:
        line = self.items[self.pos - 1][0] + 1 if self.pos else 0
        return [ln for ln in self.lines[line:] if ln.strip()]


def read_rail_dat(path) -> SliderGeometry:
    """Parse a CML ``rail.dat`` into a :class:`SliderGeometry` (walls named ``wall1``...)."""
    path = Path(path)
    lines = path.read_text(encoding="latin-1").splitlines()
    if len(lines) < 3:
        raise ValueError(f"{path}: too short for a rail.dat (title, comment, L W thickness, ...)")
    tok = _Tokens(lines[2:], str(path))
    L, W, T = tok.take(3, "L W thickness")
    n_rails, n_walls = (int(v) for v in tok.take(2, "numRails numWalls"))
    raw_rails = []
    for i in range(n_rails):
        npts, istep = (int(v) for v in tok.take(2, f"rail {i + 1}: npoints istep"))
        pts = [tok.take(3, f"rail {i + 1} vertex {k + 1}: x y wallIndex") for k in range(npts)]
        depth = tok.take(1 if istep != 0 else 3, f"rail {i + 1} depth" + ("" if istep else "s d1 d2 d3"))
        raw_rails.append((pts, istep, depth))
    walls = []
    if n_walls > 0:
        counts = [int(v) for v in tok.take(n_walls, "wall point counts")]
        for k, n in enumerate(counts):
            d = tok.take(n, f"wall {k + 1} distances")
            r = tok.take(n, f"wall {k + 1} recesses")
            walls.append(WallProfile(f"wall{k + 1}", tuple(d), tuple(r)))
    taper_len, taper_ang, base = tok.take(3, "taperLength taperAngle baseRecess")
    crown, camber, twist = tok.take(3, "crown camber twist")
    rest = tok.rest_lines()
    poi = ()
    if len(rest) >= 2:
        xs = [_num(t) for t in rest[0].split()]
        ys = [_num(t) for t in rest[1].split()]
        poi = tuple(zip(xs, ys))
    rails = []
    for i, (pts, istep, depth) in enumerate(raw_rails):
        idx = [int(p[2]) for p in pts]
        bad = [w for w in idx if not 0 <= w <= n_walls]
        if bad:
            raise ValueError(f"{path}: rail {i + 1} uses wall index {bad[0]} but only {n_walls} walls are defined")
        verts = tuple((p[0], p[1]) for p in pts)
        edge_walls = tuple(f"wall{w}" if w else None for w in idx) if any(idx) else None
        rails.append(Rail(f"rail{i + 1}", verts, depth[0] if istep != 0 else None,
                          tuple(depth) if istep == 0 else None, edge_walls))
    return SliderGeometry(L, W, T, tuple(rails), tuple(walls), taper_len, taper_ang, base, crown, camber, twist,
                          None, poi, lines[0].strip())


class _RunDat:
    """Sections of a ``run.dat``: {lower-case banner title: [lines]}."""

    def __init__(self, path: Path):
        self.path = path
        self.sections: dict[str, list[str]] = {}
        current = None
        for line in path.read_text(encoding="latin-1").splitlines():
            s = line.strip()
            if s.startswith("***") and s.endswith("***"):
                current = s.strip("*").strip().lower()
                self.sections[current] = []
            elif current is not None:
                self.sections[current].append(line)

    def section(self, *names: str) -> list[str]:
        for key, lines in self.sections.items():
            if any(n in key for n in names):
                return lines
        raise ValueError(f"{self.path}: section {names[0]!r} not found; found: {', '.join(self.sections)}")

    def values(self, section: list[str], header: str, what: str) -> list[float]:
        """Numbers on the lines after the header line starting with ``header``."""
        for i, line in enumerate(section):
            words = line.split()
            if words and words[0].lower().startswith(header.lower()):
                out = []
                for nxt in section[i + 1:]:
                    parts = nxt.split()
                    if not parts:
                        if out:
                            break
                        continue
                    try:
                        out.extend(_num(t) for t in parts)
                    except ValueError:
                        break
                if out:
                    return out
        raise ValueError(f"{self.path}: no values under a header {header!r} ({what})")

    def additional(self) -> dict[str, float]:
        """``Additional Parameters``: alternating lines of names and values."""
        try:
            lines = [ln for ln in self.section("additional") if ln.strip()]
        except ValueError:
            return {}
        out = {}
        for names, vals in zip(lines[0::2], lines[1::2]):
            try:
                out.update(zip((n.lower() for n in names.split()), (_num(v) for v in vals.split())))
            except ValueError:
                raise ValueError(f"{self.path}: Additional Parameters: {vals.strip()!r} are not numbers "
                                 f"for {names.strip()!r}") from None
        return out


def read_run_dat(path, run: int = 0) -> tuple[OperatingConditions, InterfaceForces | None, dict]:
    """Parse a CML ``run.dat`` -> (conditions of run number ``run``, forces or None, solver dict)."""
    rd = _RunDat(Path(path))
    att = rd.values(rd.section("attitude"), "hm", "initial attitude hm pitch roll")
    runs = rd.section("runs")
    n_rad, n_rpm, n_alt = (int(v) for v in rd.values(runs, "irad", "run counts")[:3])
    radii = rd.values(runs, "radii", "radii")[:n_rad]
    skews = rd.values(runs, "skew", "skews")[:n_rad]
    rpms = rd.values(runs, "rpm", "rpms")[:n_rpm]
    alts = rd.values(runs, "alt", "altitudes")[:n_alt]
    combos = [(r, s, w, a) for r, s in zip(radii, skews) for w in rpms for a in alts]
    if not 0 <= run < len(combos):
        raise ValueError(f"{path}: run {run} does not exist; the file defines {len(combos)} runs")
    radius, skew_deg, rpm, altitude = combos[run]
    if altitude != 0:
        raise ValueError(f"{path}: altitude {altitude} m: only sea level (0) is supported; set altitudes to 0")
    p0, mfp, mu = rd.values(rd.section("air"), "p0", "air p0 al vis")[:3]
    load = rd.section("load")
    f0, xf0, yf0 = rd.values(load, "f0", "preload and offsets")[:3]
    torques = rd.values(load, "xfs", "pitch/roll torques")
    rey = rd.values(rd.section("reynolds"), "ischeme", "Reynolds equation options")
    slip_code = int(rey[1])
    if slip_code not in SLIP_CODES:
        raise ValueError(f"{path}: Reynolds equation slip model code {slip_code} is not supported; "
                         f"known codes: {', '.join(f'{k} ({v})' for k, v in SLIP_CODES.items())}")
    extra = rd.additional()
    if extra.get("use_standard_air", 1) != 0:
        air = standard_air(extra.get("temperature", 25.0))
    else:
        air = AirProperties(p0, mfp, mu)
    conditions = OperatingConditions(
        rpm=rpm, radius_m=radius, skew_rad=math.radians(skew_deg), preload_n=f0 * STANDARD_GRAVITY_M_S2,
        load_offset_x_m=xf0, load_offset_y_m=yf0, pitch_torque_nm=torques[0] * NM_PER_UNM,
        roll_torque_nm=torques[1] * NM_PER_UNM, air=air, slip=SLIP_CODES[slip_code])
    contact = rd.section("contact")
    icmodel, sigma, density, ham_a, ham_b = rd.values(contact, "icmodel", "partial contact model")[:5]
    radius_asp, young, _yield, volt = rd.values(contact, "rdsasp", "asperity radius, modulus")[:4]
    poisson = rd.values(contact, "frcoe", "friction, Poisson")[1]
    if int(icmodel) not in CONTACT_CODES:
        raise ValueError(f"{path}: partial contact model icmodel = {int(icmodel)} is not supported; "
                         "known: 0 (off), 1 (Greenwood-Williamson)")
    use_imf = extra.get("use_imf", 0) != 0
    forces = None
    if use_imf or CONTACT_CODES[int(icmodel)] or volt != 0:
        forces = InterfaceForces(
            intermolecular=use_imf, hamaker_a_j=ham_a, hamaker_b_jm6=ham_b, electrostatic=volt != 0,
            voltage_v=volt, contact=CONTACT_CODES[int(icmodel)], asperity_sigma_m=sigma,
            asperity_density_per_m2=density, asperity_radius_m=radius_asp,
            composite_modulus_pa=young / (2.0 * (1.0 - poisson ** 2)))
    grid = rd.values(rd.section("grid control"), "nx", "grid nx ny")
    solver = {"nx": int(grid[0]), "ny": int(grid[1]), "initial_fh_m": att[0], "initial_pitch_rad": att[1],
              "initial_roll_rad": att[2], "equilibrium_tolerance": torques[2], "reynolds_tolerance": rey[2]}
    if _adaptive_grid(rd):
        # CML's adaptive grid -> this solver's accurate counterpart: pressure-adapted graded
        # grid with the second-order flux (config/sliders/README.md, accuracy)
        solver.update(grid="adaptive", scheme="tvd")
    return conditions, forces, solver


def _adaptive_grid(rd) -> bool:
    """``Solution Control`` iadpt != 0 (CML's adaptive grid); False if the line is absent."""
    try:
        control = rd.values(rd.section("solution control"), "istiff", "solution control")
    except ValueError:
        return False
    return len(control) >= 4 and int(control[3]) != 0


def load_cml(folder, run: int = 0) -> SliderCase:
    """Import ``folder/rail.dat`` and ``folder/run.dat`` (run number ``run`` of its radii x rpms)."""
    folder = Path(folder)
    for name in ("rail.dat", "run.dat"):
        if not (folder / name).is_file():
            raise ValueError(f"{folder}: no {name}; a CML case folder holds rail.dat and run.dat")
    geometry = read_rail_dat(folder / "rail.dat")
    conditions, forces, solver = read_run_dat(folder / "run.dat", run)
    return SliderCase(geometry, conditions, forces, solver, folder.name, str(folder))
