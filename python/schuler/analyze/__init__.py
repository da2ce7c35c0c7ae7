"""Error analysis (seed: 捷联惯导的误差分析), mirroring ``schuler::analysis``: four analyses of
the navigator's errors, and their plots.

* Covariance ([`covariance`][schuler.analyze.covariance]): the linear covariance along a
  trajectory from the 48-state phi-angle error model of the core, with its budget by error
  source ([`Covariance.budget`][schuler.analyze.Covariance.budget],
  [`format_budget`][schuler.analyze.format_budget]).
* Monte Carlo ([`montecarlo`][schuler.analyze.montecarlo]): the nonlinear simulator and
  navigator run after run, on every core or on a Dask cluster; the runs are bit-identical
  whatever the number of threads or machines that make them.
* Integrated Monte Carlo ([`integrated_montecarlo`][schuler.analyze.integrated_montecarlo]):
  the GNSS/INS filter against the exact truth, run after run: its consistency (NEES of
  position, velocity and attitude, whiteness of the innovations) and its drift in outages.
* Closed forms ([`closed_form`][schuler.analyze.closed_form]): each error source alone on a
  vehicle at rest, the nonlinear navigator against the single-channel Schuler solutions.
* Computational error ([`computational`][schuler.analyze.computational]): exact increments at
  several IMU rates through each attitude and velocity algorithm, so that only the
  mechanization's own error remains.

The covariance and the Monte Carlo work on the nine errors ``north, east, down`` [m], ``v_n,
v_e, v_d`` [m/s] and ``roll, pitch, heading`` [rad] (printed in degrees) of the geographic-frame
navigator ([`COMPONENTS`][schuler.analyze.COMPONENTS]), and read the instrument errors as
one-sigma values of random draws: a grade preset (``grade_model``) or an errors TOML
([`load_errors`][schuler.analyze.load_errors]). The plots (``plot_*``) draw each analysis's
result with matplotlib.
Derivations: ``docs/derivations/error-model.md``.
"""

# The modules are private (``_covariance`` ...): their public names would shadow the functions
# of the same name (``schuler.analyze.covariance`` is the function).
from ._closed_form import CLOSED_FORM_CASES, ClosedFormCase, closed_form
from ._computational import ALGORITHMS, ComputationalRow, computational, format_computational
from ._covariance import (
    COMPONENTS,
    JSON_KEYS,
    Covariance,
    Trajectory,
    covariance,
    format_budget,
    initial_sigma,
    load_errors,
)
from ._integrated import BLOCKS, IntegratedRuns, integrated_montecarlo
from ._montecarlo import MonteCarloRuns, montecarlo
from ._plots import plot_budget, plot_closed_form, plot_computational, plot_sigma

__all__ = [
    "ALGORITHMS",
    "BLOCKS",
    "CLOSED_FORM_CASES",
    "COMPONENTS",
    "JSON_KEYS",
    "ClosedFormCase",
    "ComputationalRow",
    "Covariance",
    "IntegratedRuns",
    "MonteCarloRuns",
    "Trajectory",
    "closed_form",
    "computational",
    "covariance",
    "format_budget",
    "format_computational",
    "initial_sigma",
    "integrated_montecarlo",
    "load_errors",
    "montecarlo",
    "plot_budget",
    "plot_closed_form",
    "plot_computational",
    "plot_sigma",
]
