"""The measurements of ``bench/compare.py`` that run inside Python, one per process so that the
peak memory is the measurement's own. Each prints ``schuler-bench key=value ...`` lines that
``compare.py`` parses (the same form as the Rust bench's file mode).

* ``batch FILE.f64 --reps R``: ``schuler.navigation.navigate(t, dtheta, dv, initial, config)``
  on arrays already in memory (read from the raw float64 rows of ``bench/workload.py``), timed
  around the call only, ``R`` passes each of ``Config.c_reference()`` and ``Config()``,
  alternated; every pass returns (and then frees) the whole solution.
* ``pyins-kernel FILE.f64 --reps R``: pyins' Numba integration kernel
  (``pyins._numba_integrate.integrate``, the loop that ``pyins.strapdown.Integrator`` calls) on
  in-memory increments. The coning and sculling terms are computed first with
  ``pyins.strapdown.compute_increments_from_imu`` (not timed), the kernel is called once on ten
  samples to compile it (the JIT is excluded from the timing), then timed on all of them.
* ``pyins-pipeline FILE.csv``: pyins' whole pipeline as a user runs it, from a fresh process:
  ``pandas.read_csv`` of the increment readings, ``compute_increments_from_imu`` and
  ``Integrator.integrate`` (which includes the Numba JIT, pyins having no ``cache=True``, and
  the conversion of every attitude to roll, pitch and heading into a DataFrame). Wall time is
  taken from outside by ``compare.py``; the stages are printed for the record.

The initial state is the workload's (``bench/workload.py``): at rest, level, heading north at
30 deg N, 114 deg E, 20 m, one sample interval before the first time stamp.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

START = time.perf_counter()

LAT_DEG, LON_DEG, H = 30.0, 114.0, 20.0


def _rows(path: str):
    import numpy as np

    rows = np.fromfile(path, dtype="<f8").reshape(-1, 7)
    return (
        np.ascontiguousarray(rows[:, 0]),
        np.ascontiguousarray(rows[:, 1:4]),
        np.ascontiguousarray(rows[:, 4:7]),
    )


def _print(**fields: object) -> None:
    print("schuler-bench " + " ".join(f"{k}={v}" for k, v in fields.items()), flush=True)


def batch(path: str, reps: int) -> None:
    import numpy as np

    from schuler.navigation import Config, navigate

    t, dtheta, dv = _rows(path)
    initial = np.array(
        [t[0] - (t[1] - t[0]), math.radians(LAT_DEG), math.radians(LON_DEG), H]
        + [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    )
    configs = {
        "c_reference": Config.c_reference(),
        "default": Config(),
        "c_reference_out": Config.c_reference(),
    }
    # Output buffers reused from run to run (a Monte Carlo loop): no fresh pages to zero.
    out = (np.zeros((len(t), 11)), np.zeros((len(t), 6)))
    times: dict[str, list[float]] = {name: [] for name in configs}
    h_ends: dict[str, float] = {}
    for rep in range(reps):
        for name, config in configs.items():
            reuse = {"out": out} if name.endswith("_out") else {}
            start = time.perf_counter()
            solution = navigate(t, dtheta, dv, initial, config=config, **reuse)
            seconds = time.perf_counter() - start
            times[name].append(seconds)
            h_end = h_ends[name] = float(solution.h[-1])
            del solution
            _print(
                config=name,
                rep=rep,
                samples=len(t),
                seconds=f"{seconds:.6f}",
                rate=f"{len(t) / seconds:.0f}",
                h_end=f"{h_end:.6f}",
            )
    for name, values in times.items():
        median = sorted(values)[len(values) // 2]
        _print(
            config=name,
            rep="median",
            samples=len(t),
            seconds=f"{median:.6f}",
            rate=f"{len(t) / median:.0f}",
            h_end=f"{h_ends[name]:.6f}",
        )


def pyins_kernel(path: str, reps: int) -> None:
    import numpy as np
    import pandas as pd
    from pyins import strapdown, transform, util
    from pyins._numba_integrate import integrate

    t, dtheta, dv = _rows(path)
    imu = pd.DataFrame(np.hstack([dtheta, dv]), index=t, columns=util.GYRO_COLS + util.ACCEL_COLS)
    increments = strapdown.compute_increments_from_imu(imu, "increment")
    n = len(increments)
    dt = np.asarray(increments.dt)
    theta = np.ascontiguousarray(increments[util.THETA_COLS])
    d_v = np.ascontiguousarray(increments[util.DV_COLS])
    lla = np.empty((n + 1, 3))
    velocity_n = np.empty((n + 1, 3))
    mat_nb = np.empty((n + 1, 3, 3))
    lla[0] = [LAT_DEG, LON_DEG, H]
    velocity_n[0] = 0.0
    mat_nb[0] = transform.mat_from_rph([0.0, 0.0, 0.0])
    start = time.perf_counter()
    integrate(dt[:10], lla, velocity_n, mat_nb, theta[:10], d_v[:10], 0, True)
    jit = time.perf_counter() - start
    times = []
    for rep in range(reps):
        start = time.perf_counter()
        integrate(dt, lla, velocity_n, mat_nb, theta, d_v, 0, True)
        seconds = time.perf_counter() - start
        times.append(seconds)
        _print(
            config="pyins",
            rep=rep,
            samples=n,
            seconds=f"{seconds:.6f}",
            rate=f"{n / seconds:.0f}",
            h_end=f"{lla[n, 2]:.6f}",
            jit_s=f"{jit:.3f}",
        )
    median = sorted(times)[len(times) // 2]
    _print(
        config="pyins",
        rep="median",
        samples=n,
        seconds=f"{median:.6f}",
        rate=f"{n / median:.0f}",
        h_end=f"{lla[n, 2]:.6f}",
    )


def pyins_pipeline(path: str) -> None:
    stages = {}
    mark = time.perf_counter()

    def stage(name: str) -> None:
        nonlocal mark
        now = time.perf_counter()
        stages[name] = now - mark
        mark = now

    import pandas as pd
    from pyins import strapdown, util

    stage("import")
    imu = pd.read_csv(path, index_col="time")
    stage("read_csv")
    increments = strapdown.compute_increments_from_imu(imu, "increment")
    stage("increments")
    pva = pd.Series(
        [LAT_DEG, LON_DEG, H, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        index=util.TRAJECTORY_COLS,
        name=imu.index[0],
    )
    trajectory = strapdown.Integrator(pva).integrate(increments)
    stage("integrate")
    _print(
        config="pyins-pipeline",
        samples=len(increments),
        h_end=f"{trajectory['alt'].iloc[-1]:.6f}",
        **{f"{k}_s": f"{v:.3f}" for k, v in stages.items()},
        in_process_s=f"{time.perf_counter() - START:.3f}",
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("what", choices=["batch", "pyins-kernel", "pyins-pipeline"])
    parser.add_argument("file")
    parser.add_argument("--reps", type=int, default=3)
    args = parser.parse_args(argv)
    if args.what == "batch":
        batch(args.file, args.reps)
    elif args.what == "pyins-kernel":
        pyins_kernel(args.file, args.reps)
    else:
        pyins_pipeline(args.file)
    return 0


if __name__ == "__main__":
    sys.exit(main())
