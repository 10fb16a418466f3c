"""What a finished case's run says went wrong, in one line each, from its profile's attributes.

A simulate job logs its warnings; a user reads the end of the Snakemake run, the regimes table,
the report, the figures and the archive summary. Each of those takes its lines from here:

- a warm-up that ended at its cap without meeting the steadiness test (``run_warmup_steady``);
- a share of the production's steps at the solver's sweep cap above ``NOTABLE_NONCONVERGED``
  (the job fails beyond ``simulate.max_nonconverged_share``; below that it ran on);
- a balance beyond its tolerance (a run kept with ``on_failed_balance: keep_going``);
- overlaps that store more than ``NOTABLE_STORED_STRAIN`` of the bed's volume at the end
  (``stored_overlap_strain``: rigid contacts never push an overlap back).

Pure Python over a mapping of attributes; :func:`profile_warnings_of` reads a file's.
"""

from __future__ import annotations

import math

from wallfriction.analysis.balance import LOWER_BOUNDS, TOLERANCES, limit_text

# a tenth of the share at which a job fails by default (simulate.max_nonconverged_share 0.01):
# the archived N = 10000 cases, within the accuracy targets, reach at most 0.085 %
NOTABLE_NONCONVERGED = 1e-3
# half the accuracy target for phi (0.5 %, docs/studies/accuracy_paper.md): removing the stored
# overlaps would dilate the bed by at most the strain they store, so below half the target they
# leave room for the run-to-run floor (0.47-0.58 % at V~ = 1); the plain V~ = 0.1 scheme stored
# 0.51 % after 300 d, the archived V~ = 1 runs 0.013-0.14 %
NOTABLE_STORED_STRAIN = 2.5e-3


def profile_warnings(attrs) -> list[str]:
    """The warnings of one case's run, from its profile's attributes (reduce's output)."""
    out = []
    if int(attrs.get("run_warmup_steady", -1)) == 0:
        out.append(f"warm-up ended at its cap ({float(attrs['run_warmup_done_displacement']):g} d) "
                   "without meeting the steadiness test")
    share = 1.0 - float(attrs.get("solver_converged_fraction", 1.0))
    if share > NOTABLE_NONCONVERGED:
        out.append(f"{100 * share:.3g} % of production steps at the sweep cap (worst residual "
                   f"{float(attrs.get('solver_residual_max', math.nan)):.2g})")
    strain = float(attrs.get("stored_overlap_strain", 0.0))
    if strain > NOTABLE_STORED_STRAIN:
        out.append(f"overlaps store {100 * strain:.2g} % of the bed's volume at the end "
                   f"(phi's target is 0.5 %; flagged above {100 * NOTABLE_STORED_STRAIN:g} %)")
    for name, tol in TOLERANCES.items():
        value = attrs.get(f"run_balance_{name}")
        if value is None:
            continue
        value = float(value)
        ok = value >= tol if name in LOWER_BOUNDS else value <= tol
        if not ok:  # NaN too
            out.append(f"balance {name} = {value:.3g} ({limit_text(name, tol)})")
    return out


def profile_warnings_of(path) -> list[str]:
    """:func:`profile_warnings` of a profile file (its attributes only)."""
    import netCDF4

    with netCDF4.Dataset(path) as ds:
        return profile_warnings({k: ds.getncattr(k) for k in ds.ncattrs()})


def summary(warnings: dict[str, list[str]]) -> str:
    """The lines a user reads at the end of a run: one per case with warnings, or none."""
    flagged = {case: lines for case, lines in warnings.items() if lines}
    if not flagged:
        return ""
    return "\n".join([f"WARNING: {len(flagged)} of {len(warnings)} case(s) need a look:"]
                     + [f"  {case}: {'; '.join(lines)}" for case, lines in sorted(flagged.items())])
