"""Import a CML Air design (``rail.dat`` + ``run.dat``) as a :class:`SliderCase`.

File format: ``shared/reference/cml_rail_format.md`` (the spec of this module).

* ``rail.dat``: free-format numbers after a title and a comment line; read as a token
  stream (Fortran ``D`` exponents accepted) except the two last records, the x and y of the
  points of interest, which are one line each.
* ``run.dat``: line-oriented sections behind ``***...***`` banners; each value line follows
  a header line. Values are found by the first word of their header line (``hm(m)``,
  ``p0(pa)``, ``f0(kg)``, ...) inside the named section, not by fixed line numbers. Read as
  latin-1 (CML writes the micro sign in some headers).

Conventions taken over at this boundary, once (so a design means what it meant in CML):

* skew: CML's sign, kept as is (:mod:`..reynolds.disk_velocity` uses CML's field
  U = Omega (R cos s + eta), V = -Omega (R sin s + xi));
* preload kgf -> N with CML's gravity constant :data:`CML_GRAVITY_M_S2` (9.81 m/s^2; an
  assumption from CML's documented kgf unit and its usual value, not checked against its
  source, which this project does not read; it differs from the standard 9.80665 by 0.03 %),
  torques uN m -> N m, skew deg -> rad;
* shear moment on (``conditions.shear_moment``): CML adds the ABS shear force times the
  slider thickness to the pitch and roll moments (format note; a rail.dat thickness ~0
  turns it off there and here alike);
* standard air (``use_standard_air`` != 0 in the Additional Parameters block, the default)
  replaces p0, mean free path and viscosity by :func:`slider_file.standard_air` at
  ``temperature``. Slip codes: :data:`SLIP_CODES`; other codes raise ValueError.
* partial contact: ``icmodel`` 0 = off, 1 = Greenwood-Williamson; ``eyoung`` and ``pratio``
  are taken as the Young's modulus and Poisson ratio of both surfaces, so the Hertz
  composite modulus is E' = E / (2 (1 - nu^2)) (an assumption: CML's manual is not at hand).

Refused (ValueError naming the field), because this solver would silently fly other
physics: altitude != 0, suspension stiffness in the balance (``usestiff`` != 0), an
accommodation coefficient != 1, humidity (``do_humidity`` != 0).

Remaining modelling differences from CML Air (what a user comparing numbers must know):

1. grid: CML's adaptive grid moves whole grid lines by its pressure-gradient criterion;
   an import flies on this solver's accurate default instead (``solver.preset``
   ``accurate``, :data:`.slider_file.SOLVER_PRESETS`: the local adaptive mesh, cells
   halved where the pressure or the gap is steep, two levels over a 128-cell base; a
   bit-patterned disk flies the graded tensor grid, preset ``graded``). run.dat's grid sections
   (``nx``, ``ny``, ``iadpt``, ``nsx``, ``dxr``, mesh refinement regions, ``isymm``) and
   the multigrid/scheme codes (``ischeme``, ``mgnest``) size and steer CML's own
   discretisation and are not used: CML's 193 x 193 is not this solver's 193 x 193.
2. discretisation: finite volumes with exact strip integrals of the gap over the faces
   (:mod:`..reynolds.face_integrals`) and a second-order upwind (tvd) flux; CML samples
   the gap at the grid. Converged results agree; single grids differ by their errors.
3. Fukui-Kaneko flow factor: this solver's fit (:mod:`..reynolds.flow_factor`, within
   0.83 % of a linearized-BGK solution), not CML's table.
4. shear force: Couette mu U / (h + 2 lambda) at the nodes, summed over the control
   volumes, plus Poiseuille -h/2 grad p integrated exactly along each face's node-to-node
   strips ((p_b - p_a) int h^-2 / int h^-3, :class:`..steady.balance.ForceBalance`). CML
   sums the same two terms over its faces; how it forms h and dp/dx there is not known
   here (measured from outside only).
5. wall profiles: the rule of :mod:`.geometry` (a wall descends to the level around its
   rail and a deeper etch removes it) is ours; the format note does not state CML's.
6. the equilibrium tolerance ``emax`` is used as this solver's relative force/moment
   tolerance; the Reynolds residual tolerance ``akmax`` is recorded but the Newton solve
   has its own (1e-8 pressure update).
"""
from __future__ import annotations

import math
from contextlib import contextmanager
from pathlib import Path

from hdd_sim_ros.core.airbearing.design.conditions import AirProperties, OperatingConditions
from hdd_sim_ros.core.airbearing.design.geometry import Rail, SliderGeometry, WallProfile
from hdd_sim_ros.core.airbearing.reynolds.interface_forces import InterfaceForces
from hdd_sim_ros.core.airbearing.design.slider_file import NM_PER_UNM, SliderCase, standard_air

CML_GRAVITY_M_S2 = 9.81
"""g of CML's kgf preload (module docstring: assumed value)."""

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


CML_NAMES = {"slider.length_m": "L", "slider.width_m": "W", "slider.thickness_m": "thickness",
             "conditions.rpm": "RPMs", "conditions.radius_m": "radii(m)", "conditions.skew_rad": "skews(deg)",
             "conditions.preload_n": "f0(kg)"}
"""This importer's field names -> the CML file's own headers, for messages."""


@contextmanager
def _named(path):
    """Re-raise a ValueError of the design's own checks naming the CML file and its header."""
    try:
        yield
    except ValueError as exc:
        text = str(exc)
        for ours, theirs in CML_NAMES.items():
            if text.startswith(ours + ":"):
                text = f"{theirs}{text[len(ours):]}"
                break
        raise ValueError(f"{path}: {text}") from None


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
    with _named(path):
        return SliderGeometry(L, W, T, tuple(rails), tuple(walls), taper_len, taper_ang, base, crown, camber,
                              twist, None, poi, lines[0].strip())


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
    load_line = rd.values(load, "f0", "preload and offsets")
    f0, xf0, yf0 = load_line[:3]
    if len(load_line) >= 6 and int(load_line[5]) != 0:
        raise ValueError(f"{path}: Load Parameters usestiff = {int(load_line[5])}: suspension pitch/roll "
                         "stiffness in the balance is not modelled; set usestiff to 0")
    torques = rd.values(load, "xfs", "pitch/roll torques")
    rey = rd.values(rd.section("reynolds"), "ischeme", "Reynolds equation options")
    slip_code = int(rey[1])
    if slip_code not in SLIP_CODES:
        raise ValueError(f"{path}: Reynolds equation slip model code {slip_code} is not supported; "
                         f"known codes: {', '.join(f'{k} ({v})' for k, v in SLIP_CODES.items())}")
    if len(rey) >= 6 and rey[5] != 1.0:
        raise ValueError(f"{path}: Reynolds equation accommodation = {rey[5]!r}: only 1 (full "
                         "accommodation) is modelled; set it to 1")
    extra = rd.additional()
    if extra.get("do_humidity", 0) != 0:
        raise ValueError(f"{path}: Additional Parameters do_humidity = {extra['do_humidity']!r}: humid air "
                         "is not modelled; set do_humidity to 0")
    if extra.get("use_standard_air", 1) != 0:
        air = standard_air(extra.get("temperature", 25.0))
    else:
        air = AirProperties(p0, mfp, mu)
    with _named(path):
        conditions = OperatingConditions(
            rpm=rpm, radius_m=radius, skew_rad=math.radians(skew_deg), preload_n=f0 * CML_GRAVITY_M_S2,
            load_offset_x_m=xf0, load_offset_y_m=yf0, pitch_torque_nm=torques[0] * NM_PER_UNM,
            roll_torque_nm=torques[1] * NM_PER_UNM, air=air, slip=SLIP_CODES[slip_code], shear_moment=True)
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
    # CML's nx, ny (Grid Control) size CML's own grid; this solver's accurate default
    # (:data:`.slider_file.SOLVER_PRESETS`) is chosen for its discretisation instead
    # (module docstring, difference 1); ``--set solver.nx=...`` still sets it. CML's akmax
    # (rey[2]) is the tolerance of CML's own Reynolds iteration, not of this solver's pressure
    # update, so it is not imported (``--set solver.reynolds_tolerance=...`` sets ours)
    solver = {"initial_fh_m": att[0], "initial_pitch_rad": att[1], "initial_roll_rad": att[2],
              "equilibrium_tolerance": torques[2]}
    return conditions, forces, solver


def load_cml(folder, run: int = 0) -> SliderCase:
    """Import ``folder/rail.dat`` and ``folder/run.dat`` (run number ``run`` of its radii x rpms)."""
    folder = Path(folder)
    for name in ("rail.dat", "run.dat"):
        if not (folder / name).is_file():
            raise ValueError(f"{folder}: no {name}; a CML case folder holds rail.dat and run.dat")
    geometry = read_rail_dat(folder / "rail.dat")
    conditions, forces, solver = read_run_dat(folder / "run.dat", run)
    return SliderCase(geometry, conditions, forces, solver, folder.name, str(folder))
