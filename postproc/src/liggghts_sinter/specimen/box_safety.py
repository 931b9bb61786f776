"""Periodic images and the pressed box: is a specimen large enough for its largest particles?

LIGGGHTS keeps one contact history per partner id, so a particle touching two periodic images of
one other particle would share one neck between both contacts (A21). A specimen is safe (A25) when,
in the densest state the process reaches, every box length exceeds 2 f E (r_1 + r_2): r_1, r_2 the
two largest radii, f the bond range (A12), E the largest thermal expansion (A15); the punch length
falls to V_solid / (L_x L_y rho_max). :func:`periodic_image_check` and :func:`image_message` mirror
the C++ twin src_plugin/periodic_image_rule.h that fix sinter/press applies at the start of a run.
Remedies (A26, A27): a cube where safe; else a box taller than wide by rho_max / phi; else the
diameters capped (each phase refitted to its Table 1 mean and std); else a refusal naming the
smallest safe scale.
"""
from __future__ import annotations

import math

import numpy as np

from ..contact_layout import BOND_RANGE_FACTOR

BOND_RANGE = BOND_RANGE_FACTOR              # contact_distance_factor of pair sinter (contact_layout.json)
T_MAX_C = 1400.0                            # hottest process temperature assumed [degC]: the paper's hottest run (A25)
T_REF_C = 20.0                              # temperature of the radii in the data file [degC] (A15)
RHO_MAX = 1.02                              # densest rho_rel of a hot-press cycle (runs end at 0.996-0.999), A25
AXES = "xyz"


def periodic_image_check(lengths, solid_volume: float, r1: float, r2: float, rho_max: float = RHO_MAX,
                         bond_range: float = BOND_RANGE, expansion: float = 1.0) -> dict:
    """The rule of the module docstring for a box of ``lengths`` (x, y, z; z pressed), its solid volume
    and its two largest radii (SI). rho_max <= 0 or at most the present density: the present box.
    Returns dict(lengths: at rho_max, shortest, axis, required, safe)."""
    lx, ly, lz = (float(v) for v in lengths)
    lz_min = min(lz, solid_volume / (lx * ly * rho_max)) if rho_max > 0 else lz
    densest = (lx, ly, lz_min)
    k = int(np.argmin(densest))                 # first of equal lengths, as the C++ twin
    required = 2.0 * bond_range * expansion * (r1 + r2)
    return dict(lengths=densest, shortest=densest[k], axis=AXES[k], required=required,
                safe=bool(densest[k] > required), rho_max=rho_max, bond_range=bond_range, expansion=expansion)


def image_message(check: dict, id_a: int, id_b: int, r_a: float, r_b: float) -> str:
    """The refusal text, character for character the C++ twin's (printf formats)."""
    lx, ly, lz = (v * 1e6 for v in check["lengths"])
    return ("particles %d and %d (r %.4g and %.4g um) can touch two periodic images of each other: at "
            "relative density %.4g the box is %.4g x %.4g x %.4g um, and its shortest length %.4g um (%s) "
            "is not above 2 x %.4g (bond range) x %.4g (thermal expansion) x (r_a + r_b) = %.4g um"
            % (id_a, id_b, r_a * 1e6, r_b * 1e6, check["rho_max"], lx, ly, lz, check["shortest"] * 1e6,
               check["axis"], check["bond_range"], check["expansion"], check["required"] * 1e6))


def box_lengths(solid_volume: float, phi: float, aspect: float = 1.0) -> np.ndarray:
    """Lengths (x, y, z) of the box at packing fraction phi with L_z / L_x = aspect."""
    lx = (solid_volume / (phi * aspect)) ** (1 / 3)
    return np.array([lx, lx, aspect * lx])


def _largest_two(sizes):
    """(ids, radii [m]) of the two largest particles of a sizes table (id, diameter_um)."""
    top = sizes.sort_values(["diameter_um", "id"], ascending=[False, True]).head(2)
    ids, r = top.id.to_list(), list(top.diameter_um * 0.5e-6)
    return (ids + [0])[:2], (r + [0.0])[:2]


def expansion_factor(alpha_max: float, T_max_C: float = T_MAX_C) -> float:
    """Largest radius factor r / r_ref of a particle of expansion coefficient alpha_max at T_max_C (A15)."""
    return 1.0 + alpha_max * (T_max_C - T_REF_C)


def check_sizes(sizes, phi: float, rho_max: float, aspect: float, expansion: float) -> dict:
    """periodic_image_check of the box at phi (aspect) holding these sizes, with the pair it names."""
    v = float(np.sum(np.pi / 6 * (sizes.diameter_um.to_numpy() * 1e-6) ** 3))
    ids, r = _largest_two(sizes)
    chk = periodic_image_check(box_lengths(v, phi, aspect), v, r[0], r[1], rho_max, expansion=expansion)
    chk.update(ids=ids, radii=r, aspect=aspect, box_at_phi=box_lengths(v, phi, aspect).tolist())
    return chk


def pressed_aspect(phi: float, rho_max: float) -> float:
    """L_z / L_x of the box that ends cubic when pressed from phi to rho_max (A26)."""
    return max(1.0, rho_max / phi)


def _cap_effect(phase: dict, cap_um: float) -> dict:
    """What the cap removes: Table 1's max, the cap, and the share of the phase's volume that its
    (uncapped) fitted distribution holds above the cap (third moment of the truncated lognormal)."""
    from scipy.special import ndtr
    from .sizes import fit_truncated_lognormal
    mu, s = fit_truncated_lognormal(phase["mean"], phase["std"], phase["min"], phase["max"])
    z = lambda d: (math.log(d) - mu) / s - 3 * s      # noqa: E731  d^3-weighted lognormal
    share = (ndtr(z(phase["max"])) - ndtr(z(cap_um))) / (ndtr(z(phase["max"])) - ndtr(z(phase["min"])))
    return dict(max_table1_um=phase["max"], cap_um=cap_um, table1_volume_above_cap=float(share))


def _attempt(draw, phases, scale: float, phi: float, rho_max: float, expansion: float) -> dict:
    """The remedies in order for one scale: dict(sizes, phases, check, caps, safe[, reason])."""
    sizes = draw(phases, scale)
    for aspect in dict.fromkeys((1.0, pressed_aspect(phi, rho_max))):
        chk = check_sizes(sizes, phi, rho_max, aspect, expansion)
        if chk["safe"]:
            return dict(sizes=sizes, phases=phases, check=chk, caps={}, safe=True)
    # cap: two particles of the cap fit the pressed box; a capped draw has a slightly different volume
    cap = chk["shortest"] / (2 * BOND_RANGE * expansion) * 1e6
    for _ in range(10):
        capped = [dict(p, max=cap) if p.get("max", 0) > cap else p for p in phases]
        measured = [p["type"] for p in phases if "file" in p]
        if (sizes[sizes.type.isin(measured)].diameter_um > cap).any():
            return dict(check=chk, safe=False, reason=f"measured sizes cannot be capped at {cap:.3g} um")
        try:
            capped_sizes = draw(capped, scale)
        except (ValueError, RuntimeError, ArithmeticError) as exc:    # the refit overflows far from feasible
            why = exc if not isinstance(exc, ArithmeticError) else "no truncated lognormal below it has Table 1's mean and std"
            return dict(check=chk, safe=False, reason=f"capping the diameters at {cap:.3g} um: {why}")
        chk = check_sizes(capped_sizes, phi, rho_max, pressed_aspect(phi, rho_max), expansion)
        if chk["safe"]:
            caps = {p["name"]: _cap_effect(p, cap) for p, c in zip(phases, capped) if c is not p}
            return dict(sizes=capped_sizes, phases=capped, check=chk, caps=caps, safe=True)
        cap = min(0.995 * cap, chk["shortest"] / (2 * BOND_RANGE * expansion) * 1e6)
    return dict(check=chk, safe=False, reason=f"no cap down to {cap:.3g} um made it safe")


def safe_specimen(draw, phases, scale: float, phi: float, rho_max: float = RHO_MAX, seed=None,
                  expansion: float = 1.0) -> dict:
    """Sizes and box of a specimen that cannot outgrow its pressed box: ``draw(phases, scale)`` gives the
    sizes (id, type, diameter_um); ``expansion``: :func:`expansion_factor` of the hottest state. Returns dict(sizes, phases (capped where needed), check, caps: per capped
    phase its effect). ValueError naming the smallest safe scale (steps of 0.01) if nothing helps."""
    res = _attempt(draw, phases, scale, phi, rho_max, expansion)
    if res["safe"]:
        return res
    chk = res["check"]
    smallest = next((s / 100 for s in range(math.floor(scale * 100) + 1, 101)
                     if _attempt(draw, phases, s / 100, phi, rho_max, expansion)["safe"]), None)
    where = (f"smallest safe scale for seed {seed}: {smallest:g}" if smallest is not None
             else "no scale up to 1 is safe")
    raise ValueError(image_message(chk, chk["ids"][0], chk["ids"][1], *chk["radii"])
                     + f" (box aspect {chk['aspect']:.3g}; {res['reason']}); {where} "
                     f"(or a lower --rho-max if the process stays below rho_rel {rho_max:g})")


def report(res: dict) -> dict:
    """The checks.json entry of a safe specimen: the rule's numbers, the box shape and the caps."""
    chk = res["check"]
    return dict(rho_max=chk["rho_max"], bond_range=chk["bond_range"], expansion=chk["expansion"],
                box_aspect=chk["aspect"], box_at_phi_um=[v * 1e6 for v in chk["box_at_phi"]],
                box_at_rho_max_um=[v * 1e6 for v in chk["lengths"]], shortest_um=chk["shortest"] * 1e6,
                axis=chk["axis"], required_um=chk["required"] * 1e6, largest_ids=chk["ids"],
                largest_radii_um=[r * 1e6 for r in chk["radii"]], caps=res["caps"])


def format_report(rep: dict) -> str:
    """One line for the generator's output."""
    caps = "; ".join(f"{n} diameters capped at {c['cap_um']:.3f} um (Table 1 max {c['max_table1_um']:g} um; "
                     f"{c['table1_volume_above_cap']:.1%} of its Table 1 volume lies above)"
                     for n, c in rep["caps"].items())
    return (f"periodic images (A25): box aspect {rep['box_aspect']:.3f}, at rho_rel {rep['rho_max']:g} the "
            f"shortest length {rep['shortest_um']:.2f} um ({rep['axis']}) > {rep['required_um']:.2f} um needed by the "
            f"two largest particles (r {rep['largest_radii_um'][0]:.3f}, {rep['largest_radii_um'][1]:.3f} um)"
            + (f"; {caps}" if caps else ""))
