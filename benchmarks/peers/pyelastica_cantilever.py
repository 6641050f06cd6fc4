"""PyElastica cantilever under a tip force: static equilibrium by damped dynamics.

Runs in the benchmarks' own peer environment (``benchmarks/.venv-peers``), never in the
project's: ``run_all.py`` / ``work_precision.py`` start it as a subprocess and read the JSON
it prints on its last line.

Nondimensional set-up matching the SC benchmark: length ``L = 1``, bending stiffness
``EI = 1`` (a circular rod of radius ``r``: ``E = 4 / (pi r^4)``), mass per length 1, one end
clamped (``OneEndFixedBC``), a dead force ``(fx, fy)`` on the last node (``EndpointForces``,
ramped up over ``ramp`` time units), ``AnalyticalLinearDamper`` (uniform constant, the
protocol PyElastica's docs recommend), ``PositionVerlet``. The rod is integrated in chunks
until the largest nodal speed falls below ``vtol`` (in L / T, ``T = sqrt(rho A L^4 / EI) = 1``),
which leaves a remaining motion of about ``vtol / damping`` L.

Modelling difference to the inextensible Euler-Bernoulli elastica: a Cosserat rod also
stretches (strain ``N / EA``) and shears (``V / (alpha_c G A)``); with ``EI = 1`` these are of
order ``|f| r^2 / 4`` (``EA = 4 / r^2``), i.e. about 1e-4 L for ``r = 0.01`` and ``|f| = 5``.
"""

import argparse
import json
import math
import sys
import time

import numpy as np


def build(n_elements, force, radius, shear_ratio, damping, dt, ramp):
    import elastica as ea

    class Sim(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.Damping):
        pass

    sim = Sim()
    area = math.pi * radius**2
    youngs = 4.0 / (math.pi * radius**4)  # EI = E pi r^4 / 4 = 1
    rod = ea.CosseratRod.straight_rod(
        n_elements,
        np.zeros(3),
        np.array([1.0, 0.0, 0.0]),
        np.array([0.0, 1.0, 0.0]),
        1.0,
        radius,
        1.0 / area,  # density: mass per length rho A = 1
        youngs_modulus=youngs,
        shear_modulus=shear_ratio * youngs,
    )
    sim.append(rod)
    sim.constrain(rod).using(
        ea.OneEndFixedBC, constrained_position_idx=(0,), constrained_director_idx=(0,)
    )
    sim.add_forcing_to(rod).using(
        ea.EndpointForces, np.zeros(3), np.array([force[0], force[1], 0.0]), ramp_up_time=ramp
    )
    sim.dampen(rod).using(ea.AnalyticalLinearDamper, uniform_damping_constant=damping,
                          time_step=dt)
    sim.finalize()
    return sim, rod


def relax(n_elements, force, radius, shear_ratio, damping, dt, ramp, vtol, max_time,
          check_every=500):
    """Integrate to rest; returns tip, steps, simulated time, wall time, final speed."""
    import elastica as ea

    t0 = time.perf_counter()
    sim, rod = build(n_elements, force, radius, shear_ratio, damping, dt, ramp)
    stepper = ea.PositionVerlet()
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    t, steps, speed = 0.0, 0, math.inf
    while t < max_time:
        for _ in range(check_every):
            t = stepper.step(sim, t, dt)
        steps += check_every
        speed = float(np.max(np.abs(rod.velocity_collection)))
        if not math.isfinite(speed):
            break
        if t > ramp and speed < vtol:
            break
    wall = time.perf_counter() - t0
    tip = rod.position_collection[:, -1]
    return {
        "n_elements": n_elements,
        "tip": [float(tip[0]), float(tip[1])],
        "steps": steps,
        "sim_time": float(t),
        "wall_time": wall,
        "setup_time": t_build,
        "final_speed": speed,
        "converged": bool(math.isfinite(speed) and speed < vtol),
        "max_strain": float(np.max(np.abs(rod.sigma))),
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-elements", type=int, nargs="+", default=[25, 50, 100, 200])
    ap.add_argument("--force", type=float, nargs=2, default=[0.0, 5.0])
    ap.add_argument("--radius", type=float, default=0.01, help="rod radius / L")
    ap.add_argument("--shear-ratio", type=float, default=1.0, help="G / E")
    ap.add_argument("--damping", type=float, default=8.0, help="uniform damping, 1/T")
    ap.add_argument("--cfl", type=float, default=0.5,
                    help="time step as a fraction of the estimated stability limit")
    ap.add_argument("--ramp", type=float, default=0.5, help="force ramp-up time, T")
    ap.add_argument("--vtol", type=float, default=1e-8, help="stop below this speed, L/T")
    ap.add_argument("--max-time", type=float, default=40.0, help="give up after this, T")
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args(argv)
    import elastica

    out = {"pyelastica": getattr(elastica, "__version__", None), "numpy": np.__version__,
           "python": sys.version.split()[0], "args": vars(args), "runs": []}
    try:
        from elastica.version import VERSION

        out["pyelastica"] = VERSION
    except ImportError:
        pass
    r = args.radius
    # Warm-up: numba compiles the kernels on first use (cached on disk afterwards).
    t0 = time.perf_counter()
    relax(8, args.force, r, args.shear_ratio, args.damping, 1e-5, args.ramp, 1e30, 1e-5 * 10,
          check_every=10)
    out["warmup_time"] = time.perf_counter() - t0
    for n in args.n_elements:
        dx = 1.0 / n
        # Highest frequencies (EI = rho A = L = 1): axial ~ 2 sqrt(EA)/dx = 4 / (r dx), and
        # the element rotation held by shear, sqrt(alpha G A / (rho I)) = 4 sqrt(alpha G/E)/r^2.
        omega = max(4.0 / (r * dx), 4.0 * math.sqrt(27.0 / 28.0 * args.shear_ratio) / r**2)
        dt = args.cfl * 2.0 / omega
        runs = [relax(n, args.force, r, args.shear_ratio, args.damping, dt, args.ramp,
                      args.vtol, args.max_time) for _ in range(args.repeats)]
        best = dict(runs[0])
        best["dt"] = dt
        best["wall_times"] = [x["wall_time"] for x in runs]
        best["wall_time"] = float(np.median(best["wall_times"]))
        out["runs"].append(best)
        print(f"# n={n} dt={dt:.3g} steps={best['steps']} wall={best['wall_time']:.2f}s "
              f"tip={best['tip']} converged={best['converged']}", file=sys.stderr, flush=True)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
