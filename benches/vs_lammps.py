"""granshear side by side with LAMMPS on the same scene: ``python benches/vs_lammps.py``.

The scene: nu = 0.3, e = 0.5, L = 200 d (J = 15279 disks), simple shear at gamma = 1 in a
Lees-Edwards cell. Units d = 1, m = 1, gamma = 1; stresses in rho d^2 gamma^2 with
rho = 4 m / (pi d^2), normal stresses positive in compression, tables list -T21 (SPEC 1, 5).

1. granshear (default overlap strategy, ``_core.Simulation``) runs ``--warmup`` collisions per
   disk from its random start, stops on a zero sliding offset, and hands that steady state
   (positions and velocities) to LAMMPS. It then times ``--collisions-per-disk`` collisions per
   disk (2 N_coll / J) in 10 batches (batch means give the error bars).
2. LAMMPS (its PyPI wheel, one MPI rank; OPENMP threads with ``--threads`` > 1) runs the same
   disks as soft spheres: GRANULAR ``pair_style gran/hooke`` (normal spring-dashpot only: no
   tangential spring, damping or friction, as granshear's smooth disks), ``atom_style sphere``,
   ``dimension 2``, ``fix nve/sphere disc``, ``fix enforce2d``, a triclinic box sheared by
   ``fix deform 1 xy erate 1 remap v flip no``, step t_c/50.
   gran/hooke's force is F = k_n delta - m_eff gamma_n v_n, so gamma_n is per unit effective
   mass (m_eff = m/2): with eta = gamma_n/2 the overlap obeys delta'' + 2 eta delta' +
   (k_n/m_eff) delta = 0, t_c = pi / sqrt(k_n/m_eff - eta^2), e = exp(-eta t_c), hence
   gamma_n = -2 ln(e) / t_c and k_n = m_eff ((pi/t_c)^2 + (ln(e)/t_c)^2).
   Flip by hand: with ``flip yes`` and ``neigh_modify check yes`` LAMMPS now and then moves a
   disk across the sheared boundary without its velocity shift (seen when this benchmark was
   planned). Here the neighbour list is rebuilt every step (``every 1 delay 0 check no``), the
   box never flips by itself: the run goes in segments of strain 1/2 in which the tilt goes
   from -L/2 to 0 or from 0 to L/2, and after a segment that ends at +L/2 the tilt is set to
   -L/2 with ``change_box all xy delta -L`` (no remap: the same lattice of images, disks keep
   their positions and velocities; a disk that is then outside the box is wrapped across x
   only, which shifts no velocity). After each segment the script checks the tilt and that no
   disk is off the shear profile by anything like gamma L (the sign of a missed shift).
   LAMMPS starts from granshear's state at tilt 0, runs ``--warmup-strain`` (discarded: hard
   to soft disks), an untimed strain 1/2 that checks the collision count (below), then the
   measured strain, timed: ``--strain``, or by default what gives granshear's collisions per
   disk at the collision rate of that check window.
   Stresses: kinetic part sum m (v - v_s)(v - v_s) / L^2 from ``compute temp/deform`` (v_s the
   imposed profile gamma (y - y_lo), the same as granshear's gamma (y - L/2) once granshear's
   velocities are shifted by gamma L/2 on hand-over), collisional part the pair virial
   (``compute pressure NULL virial``), both averaged over every step by ``fix ave/time``.
   Collisions: ``compute contact/atom`` summed gives twice the number of touching pairs; each
   contact of the linear spring-dashpot lasts t_c (independent of the impact speed), so the
   collision rate is <touching pairs> / t_c and the collisions per disk over a time Theta are
   2 <touching pairs> Theta / (J t_c). Checked once per run, untimed, over strain 1/2: contacts
   that begin, counted step by step from the touching pairs of ``compute pair/local dist``
   (IDs from ``compute property/local patom1 patom2``), agree with that estimate within about
   1% for t_c <= 0.02 (oblique contacts end a little sooner than t_c: +3% at t_c = 0.05).
   granshear's count includes its repeat contacts (a pair still overlapping and approaching
   the step after its impulse, about 1.4% of its collisions here).
   Error bars: granshear's from 10 batch means; LAMMPS's the larger of its own (means over
   segments of strain 1/2) and granshear's batch spread scaled to LAMMPS's strain, since slow
   large-scale velocity modes (SPEC 4) move the kinetic T11 over tens of units of strain.
3. Printed: both wall times (only the measured part), collisions per second, the ratio of wall
   time per collision per disk (the ratio of wall times at equal collisions per disk), and both
   stress tables with LAMMPS's relative difference. When LAMMPS runs fewer collisions per disk
   than granshear (``--strain``, because LAMMPS is slow), the ratio is of rates per collision
   and the output says so.

LAMMPS is installed only for this benchmark, not as a project dependency:
``pip install 'lammps[mpi]'`` (or ``pip install lammps``).
"""

from __future__ import annotations

import argparse
import ctypes
import glob
import math
import os
import sys
import time

import numpy as np

import granshear as gs
from granshear import _core

INSTALL = ("LAMMPS's Python module is missing. It is not a granshear dependency; install it for "
           "this benchmark only:\n    pip install 'lammps[mpi]'    (or: pip install lammps)")
BATCHES = 10


def load_lammps():
    """The ``lammps`` class, or exit with how to install it."""
    # The 'lammps[mpi]' wheel links libmpi.so.12, which the mpich wheel puts in <prefix>/lib,
    # off the loader's path: load it first so that liblammps finds it.
    for lib in glob.glob(os.path.join(sys.prefix, "lib", "libmpi.so*")):
        try:
            ctypes.CDLL(lib, mode=ctypes.RTLD_GLOBAL)
            break
        except OSError:
            pass
    try:
        from lammps import lammps
    except ImportError:
        print(INSTALL, file=sys.stderr)
        sys.exit(2)
    try:
        probe = lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    except OSError as err:
        print(f"LAMMPS's library does not load ({err}).\n{INSTALL}", file=sys.stderr)
        sys.exit(2)
    if not probe.has_style("pair", "gran/hooke"):
        print("this LAMMPS has no GRANULAR package (pair_style gran/hooke)", file=sys.stderr)
        sys.exit(2)
    probe.close()
    return lammps


def hooke(e: float, tc: float, m_eff: float = 0.5) -> tuple[float, float]:
    """k_n and gran/hooke's gamma_n (per unit effective mass) for restitution e, contact t_c."""
    eta = -math.log(e) / tc
    return m_eff * ((math.pi / tc) ** 2 + eta**2), 2.0 * eta


def tables(kin: np.ndarray, col: np.ndarray) -> dict[str, np.ndarray]:
    """(n, 3) arrays of T11, T22, T21 per batch -> mean, standard error and spread of the
    batch means, of each part."""
    out = {}
    for name, a in (("kinetic", kin), ("collisional", col), ("total", kin + col)):
        std = a.std(axis=0, ddof=1) if len(a) > 1 else np.full(3, np.nan)
        out[name] = np.array([a.mean(axis=0), std / math.sqrt(len(a)), std])
    return out


def run_granshear(args) -> dict:
    scene = gs.Scene(nu=args.nu, e=args.e, L=args.L, seed=args.seed)
    sim = _core.Simulation(scene.core_scene(), threads=args.threads)
    n = sim.n_disks
    t0 = time.perf_counter()
    sim.run_collisions(args.warmup * n // 2)
    while not sim.offset == 0.0:
        sim.run_collisions(2**62, stop_at_zero_offset=True)
    warm_wall = time.perf_counter() - t0
    sim.take_batch()
    state = dict(positions=sim.positions().copy(), velocities=sim.velocities().copy(),
                 time=sim.time)
    target = args.collisions_per_disk * n // 2
    scale = math.pi / 4.0 / args.L**2
    kin, col, coll, dur, steps = [], [], 0, 0.0, 0
    wall = 0.0
    for k in range(BATCHES):
        goal = target * (k + 1) // BATCHES - target * k // BATCHES
        t0 = time.perf_counter()
        sim.run_collisions(goal)
        wall += time.perf_counter() - t0
        b = sim.take_batch()
        kx, kxy, ky = b.kinetic
        c = b.impulse_moment
        kin.append(np.array([kx, ky, kxy]) * scale / b.duration)
        col.append(np.array([c[0], c[3], c[2]]) * scale / b.duration)
        coll += b.collisions
        dur += b.duration
        steps += b.steps
    return dict(n=n, real_nu=scene.real_nu, wall=wall, warm_wall=warm_wall, collisions=coll,
                strain=dur, steps=steps, cpd=2 * coll / n, state=state,
                tolerance=scene.tolerance, stress=tables(np.array(kin), np.array(col)))


def run_lammps(args, lammps, state: dict, n: int, strain: float | None, cpd: float) -> dict:
    """LAMMPS from granshear's ``state``, for ``strain`` (None: for ``cpd`` collisions per
    disk at the collision rate of its untimed count window)."""
    L, tc, e = args.L, args.tc, args.e
    half = max(1, math.ceil(0.5 / (tc / args.steps_per_contact)))  # steps per strain 1/2
    dt = 0.5 / half
    kn, gn = hooke(e, tc)
    cmd = ["-log", "none", "-screen", "none", "-nocite"]
    if args.threads > 1:
        cmd += ["-sf", "omp", "-pk", "omp", str(args.threads)]
    lmp = lammps(cmdargs=cmd)
    setup = f"""
units lj
dimension 2
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
region cell prism 0 {L!r} 0 {L!r} -0.5 0.5 0 0 0 units box
create_box 1 cell
"""
    lmp.commands_string(setup)
    pos, vel = state["positions"], state["velocities"].copy()
    vel[:, 0] += 0.5 * L  # LAMMPS's profile is gamma (y - y_lo), granshear's gamma (y - L/2)
    x = np.zeros((n, 3))
    x[:, :2] = pos
    v = np.zeros((n, 3))
    v[:, :2] = vel
    lmp.create_atoms(n, list(range(1, n + 1)), [1] * n, x.ravel().tolist(), v.ravel().tolist())
    lmp.commands_string(f"""
set group all diameter 1.0
set group all mass 1.0
pair_style gran/hooke {kn!r} 0.0 {gn!r} 0.0 0.0 0
pair_coeff * *
neighbor {args.skin!r} bin
neigh_modify every 1 delay 0 check no
fix integrate all nve/sphere disc
fix flat all enforce2d
timestep {dt!r}
compute tdef all temp/deform
compute vir all pressure NULL virial
compute touch all contact/atom
compute ntouch all reduce sum c_touch
thermo 0
fix avg all ave/time 1 {half} {half} c_tdef[1] c_tdef[2] c_tdef[4] c_vir[1] c_vir[2] c_vir[4] &
    c_ntouch
""")
    mass = np.ctypeslib.as_array(lmp.extract_atom("rmass"), shape=(n,))
    assert abs(mass.min() - 1.0) < 1e-12 and abs(mass.max() - 1.0) < 1e-12, "disk mass is not 1"

    tilt = 0.0

    def touching_pairs() -> set[tuple[int, int]]:
        dist = lmp.numpy.extract_compute("pdist", 2, 1)
        if dist is None or len(dist) == 0:
            return set()
        ids = np.asarray(lmp.numpy.extract_compute("pids", 2, 2))[np.asarray(dist) < 1.0]
        return set(map(tuple, np.sort(ids.astype(np.int64), axis=1).tolist()))

    def segment(count: bool = False) -> tuple[np.ndarray, int]:
        """Strain 1/2; with ``count``, step by step, counting contacts that begin."""
        nonlocal tilt
        if tilt > 0.25 * L:  # the previous segment ended at +L/2: the same lattice at -L/2
            lmp.command(f"change_box all xy delta {-L!r} units box")
            tilt -= L
        lmp.command("fix shear all deform 1 xy erate 1.0 remap v flip no")
        new = 0
        if count:
            lmp.command("compute pdist all pair/local dist")
            lmp.command("compute pids all property/local patom1 patom2")
            s0 = int(lmp.get_thermo("step"))
            lmp.command(f"run 0 start {s0} stop {s0 + half} post no")
            prev = touching_pairs()
            for _ in range(half):
                lmp.command(f"run 1 start {s0} stop {s0 + half} pre no post no")
                cur = touching_pairs()
                new += len(cur - prev)
                prev = cur
            lmp.command("uncompute pdist")
            lmp.command("uncompute pids")
        else:
            lmp.command(f"run {half} post no")
        lmp.command("unfix shear")
        tilt += 0.5 * L
        box_tilt = lmp.extract_box()[2]
        assert abs(box_tilt - tilt) < 1e-6 * L, (box_tilt, tilt)
        # A disk moved across the sheared boundary without its velocity shift would stand
        # out by gamma L from the profile gamma (y - y_lo).
        xs = lmp.numpy.extract_atom("x")
        vs = lmp.numpy.extract_atom("v")
        worst = float(np.abs(vs[:n, 0] - xs[:n, 1]).max())
        if worst > 0.25 * L:
            raise RuntimeError(f"LAMMPS: a disk is {worst:.1f} gamma d off the shear profile: "
                               "a boundary crossing without its velocity shift")
        vals = np.array([lmp.extract_fix("avg", 0, 1, i) for i in range(7)])
        return vals, new

    t0 = time.perf_counter()
    for _ in range(max(1, round(args.warmup_strain / 0.5))):
        segment()
    warm_wall = time.perf_counter() - t0
    # Check of the collision count (untimed, strain 1/2): contacts that begin, counted step by
    # step from the touching pairs (compute pair/local), against <touching pairs> Theta / t_c.
    vals, begun = segment(count=True)
    count_check = (begun, vals[6] / 2.0 * 0.5 / tc)
    if strain is None:
        strain = cpd / (2.0 * vals[6] / 2.0 / tc / n)
    segs = max(2, round(strain / 0.5))
    rows = []
    t0 = time.perf_counter()
    for _ in range(segs):
        rows.append(segment()[0])
    wall = time.perf_counter() - t0
    lmp.close()
    a = np.array(rows)
    s = math.pi / 4.0  # P / (rho d^2 gamma^2), rho = 4/pi
    kin = a[:, 0:3] / L**2 * s
    col = a[:, 3:6] * s
    strain = 0.5 * segs
    touching = a[:, 6].mean() / 2.0
    coll = touching * strain / tc
    return dict(wall=wall, warm_wall=warm_wall, dt=dt, kn=kn, gn=gn, strain=strain,
                steps=half * segs, collisions=coll, count_check=count_check, cpd=2 * coll / n,
                touching=touching,
                stress=tables(kin, col))


def print_tables(g: dict, lm: dict) -> None:
    print("\nerrors: granshear's standard error of 10 batch means; LAMMPS's the larger of its "
          "own (batches of strain 1/2) and granshear's batch spread scaled to LAMMPS's strain")
    print(f"{'T / (rho d^2 gamma^2)':<24}{'T11':>26}{'T22':>26}{'-T21':>26}")
    for part in ("kinetic", "collisional", "total"):
        for who, r in (("granshear", g), ("LAMMPS", lm)):
            mean, err, _ = r["stress"][part]
            sign = np.array([1.0, 1.0, -1.0])
            cells = "".join(f"{m:>14.4f} ± {s:<9.4f}"
                            for m, s in zip(mean * sign, err, strict=True))
            print(f"{part + ' ' + who:<24}{cells}")
        gm, ge, _ = g["stress"][part]
        lmn, le, _ = lm["stress"][part]
        rel = lmn / gm - 1.0
        rel_err = np.hypot(le / gm, lmn * ge / gm**2)
        cells = "".join(f"{100 * d:>13.2f}% ± {100 * s:<5.2f}%  "
                        for d, s in zip(rel, rel_err, strict=True))
        print(f"{part + ' LAMMPS/gs-1':<24}{cells}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--L", type=float, default=200.0, help="cell side in d (default 200)")
    ap.add_argument("--nu", type=float, default=0.3)
    ap.add_argument("--e", type=float, default=0.5)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--tc", type=float, default=0.02,
                    help="LAMMPS contact time t_c in 1/gamma (default 0.02)")
    ap.add_argument("--steps-per-contact", type=float, default=50.0,
                    help="LAMMPS step = t_c / this (default 50)")
    ap.add_argument("--skin", type=float, default=0.1, help="LAMMPS neighbour skin in d")
    ap.add_argument("--collisions-per-disk", type=int, default=500,
                    help="granshear's measured collisions per disk, 2 N_coll / J (default 500)")
    ap.add_argument("--strain", type=float, default=None,
                    help="LAMMPS's measured strain (default: granshear's collisions per disk)")
    ap.add_argument("--warmup", type=int, default=100,
                    help="granshear collisions per disk before the hand-over (default 100)")
    ap.add_argument("--warmup-strain", type=float, default=1.0,
                    help="LAMMPS strain discarded after the hand-over (default 1)")
    ap.add_argument("--threads", type=int, default=1,
                    help="granshear threads and LAMMPS OpenMP threads (default 1)")
    ap.add_argument("--quick", action="store_true",
                    help="smoke check: L = 40, 50 collisions per disk")
    args = ap.parse_args()
    if args.quick:
        args.L, args.collisions_per_disk, args.warmup = 40.0, 50, 30
        args.warmup_strain = 0.5
    lammps = load_lammps()

    g = run_granshear(args)
    n = g["n"]
    print(f"nu = {args.nu} (J = {n}, real nu = {g['real_nu']:.5f}), e = {args.e}, "
          f"L = {args.L:g}, gamma = 1; granshear {gs.__version__} ({_core.BUILD_PROFILE}), "
          f"overlap tolerance {g['tolerance']:g} d; LAMMPS gran/hooke t_c = {args.tc:g}, "
          f"dt = t_c/{args.steps_per_contact:g}; {args.threads} thread(s) each")
    lm = run_lammps(args, lammps, g["state"], n, args.strain, g["cpd"])
    # Slow large-scale velocity modes make stresses over a few units of strain wander more
    # than the spread of LAMMPS's own segment means (strain 1/2 each) shows: its error is the
    # larger of that and granshear's batch spread scaled to LAMMPS's strain.
    g_batch = g["strain"] / BATCHES
    for part in ("kinetic", "collisional", "total"):
        own = lm["stress"][part]
        own[1] = np.maximum(own[1], g["stress"][part][2] * math.sqrt(g_batch / lm["strain"]))
    print(f"LAMMPS k_n = {lm['kn']:.6g}, gamma_n = {lm['gn']:.6g} (per unit m_eff), "
          f"dt = {lm['dt']:.6g}, skin {args.skin:g}, neighbour list every step, flip by hand")
    print(f"granshear: {g['cpd']:8.1f} collisions per disk, strain {g['strain']:7.2f}, "
          f"{g['steps']:8d} steps, wall {g['wall']:8.2f} s, {g['collisions'] / g['wall']:10.4g} "
          f"collisions/s, {g['steps'] * n / g['wall'] / 1e6:7.2f} M disk-steps/s "
          f"(warm-up {args.warmup} per disk, {g['warm_wall']:.1f} s, not timed)")
    print(f"LAMMPS:    {lm['cpd']:8.1f} collisions per disk, strain {lm['strain']:7.2f}, "
          f"{lm['steps']:8d} steps, wall {lm['wall']:8.2f} s, "
          f"{lm['collisions'] / lm['wall']:10.4g} collisions/s, "
          f"{lm['steps'] * n / lm['wall'] / 1e6:7.2f} M atom-steps/s "
          f"(warm-up strain {args.warmup_strain:g}, {lm['warm_wall']:.1f} s, not timed; "
          f"{lm['touching']:.1f} touching pairs on average)")
    begun, est = lm["count_check"]
    print(f"LAMMPS collision count check over strain 1/2 (untimed): {begun} contacts began, "
          f"<touching pairs> Theta / t_c = {est:.0f} ({100 * (est / max(begun, 1) - 1):+.1f}%)")
    print(f"collisions per disk per unit strain: granshear {g['cpd'] / g['strain']:.3f}, "
          f"LAMMPS {lm['cpd'] / lm['strain']:.3f}; wall time per unit strain LAMMPS / "
          f"granshear = {lm['wall'] / lm['strain'] / (g['wall'] / g['strain']):.1f}")
    per_g = g["wall"] / g["cpd"]
    per_l = lm["wall"] / lm["cpd"]
    if abs(lm["cpd"] / g["cpd"] - 1.0) < 0.05:
        print(f"wall time LAMMPS / granshear at the same collisions per disk: "
              f"{lm['wall'] / g['wall']:.1f} (per collision: {per_l / per_g:.1f})")
    else:
        print(f"LAMMPS ran {lm['cpd']:.1f} collisions per disk, granshear {g['cpd']:.1f}: not "
              f"the same; the ratio is of wall time per collision per disk: LAMMPS / granshear "
              f"= {per_l / per_g:.1f} (LAMMPS would need about {per_l * g['cpd']:.0f} s for "
              f"granshear's {g['cpd']:.0f} collisions per disk)")
    print_tables(g, lm)
    worst = max(abs(lm["stress"][p][0][i] / g["stress"][p][0][i] - 1.0)
                for p in ("kinetic", "collisional", "total") for i in range(3))
    print(f"\nlargest relative difference {100 * worst:.2f}% (target: within 3%); "
          f"speed ratio target: >= 100")


if __name__ == "__main__":
    main()
