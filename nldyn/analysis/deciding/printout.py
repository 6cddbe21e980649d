"""The printed form of a :class:`~nldyn.analysis.deciding.classification.Classification`: the label and its evidence in
at most PRINT_LINES lines of PRINT_WIDTH columns (``print(c)``), or everything, the thresholds included
(``c.explain()``)."""

from __future__ import annotations

import textwrap

import numpy as np

from ..signals.chaos01 import MIN_SAMPLES
from .regimes import maxima

PRINT_WIDTH, PRINT_LINES = 100, 12
"""A printed Classification: lines of at most PRINT_WIDTH columns, at most PRINT_LINES of them (explain(): no
limit on the count)."""


def _wrapped(line: str, first: bool, verbose: bool, rows: int = 2) -> str:
    """``line`` indented under the title line and wrapped at PRINT_WIDTH; the short form keeps at most ``rows``
    rows of it, the last one cut with " ..." (the whole of it is explain()'s)."""
    if first:
        return line
    wrapped = textwrap.wrap(line, PRINT_WIDTH, initial_indent="  ", subsequent_indent="    ", break_on_hyphens=False)
    if not verbose and len(wrapped) > rows:
        rest = " ".join(r.strip() for r in wrapped[rows - 1:])
        indent = "  " if rows == 1 else "    "
        wrapped = [*wrapped[:rows - 1], indent + textwrap.shorten(rest, PRINT_WIDTH - len(indent), placeholder=" ...",
                                                                  break_on_hyphens=False)]
    return "\n".join(wrapped)


def classification_text(c, verbose: bool) -> str:
    """The printed form of the Classification ``c``: at most PRINT_LINES lines of PRINT_WIDTH columns, or, with
    ``verbose`` (``explain()``), every reason on a line of its own and the thresholds."""
    if c.period is None:
        within = c.thresholds.get("max_period")
        shape = ("no period: the run ended early" if c.status != "ok" else
                 "no period: the section does not repeat" + (f" within {within} {c.period_unit}" if within
                                                              else ""))
    else:
        counted = "no counted maxima" if c.cycles is None else maxima(c.cycles)
        shape = (f"period {c.period} {c.period_unit}, {counted} of {c.observable} per response "
                 f"period ({c.loops} distinct loop{'' if c.loops == 1 else 's'}, spread {c.loop_spread:.2%})")
    tests = f"0-1 test K = {c.k01:.3f}{_k01_note(c)}, section spread {c.section_spread:.3g}"
    if c.period is None:  # the torus test: it says nothing about a periodic response
        tests += f", closed-curve ratio {c.closed_curve:.3g}"
    lines = [
        f"{c.system}: {c.label}",
        shape + (f", {c.rotations} rotations" if c.rotations is not None else "")
        + f", amplitude {c.amplitude:.6g}",
        _exponent_line(c, verbose).strip(),
        tests,
        f"transient {c.transient.periods} {c.period_unit} ({c.transient.mode}: {c.transient.outcome})",
    ]
    if c.region_fractions:
        fr = ", ".join(f"{k} {v:.3f}" for k, v in c.region_fractions.items())
        said = ", ".join(f"{v}" for v in c.diagnostics.values())
        lines.append(f"switching regions: {fr}" + (f" ({said})" if said else ""))
    if verbose:
        lines.append("decided by:")
        lines += [f"  {r}" for r in c.reasons]
    else:
        lines.append("decided by: " + "; ".join(c.reasons))
    v, o = c.verification, c.orbit
    if v is not None:
        lines.append(f"convergence: {v}" if verbose else
                     f"convergence: RK4 order {v.step_order:.1f}; label {'stable' if v.stable else 'NOT stable'} "
                     f"under h/2 and 2x transient ({v.half_step}, {v.double_transient}); exponent +- "
                     f"{v.lle_total_error:.2g} with that")
    if o is not None:
        mu = ", ".join(f"{m.real:.6g}{m.imag:+.3g}i" if m.imag else f"{m.real:.6g}" for m in o.multipliers)
        lines.append(f"periodic orbit (Newton on P^{o.period}): {o.status}, residual {o.residual:.2g} after "
                     f"{o.iterations} iterations; Floquet multipliers {mu}; max |mu| = "
                     f"{o.max_abs_multiplier:.6g} ({'stable' if o.stable else 'unstable'}, leading "
                     f"{o.leading_kind})" if verbose else
                     f"periodic orbit (P^{o.period}): {o.status}, max |Floquet multiplier| {o.max_abs_multiplier:.4g} "
                     f"({'stable' if o.stable else 'unstable'}, leading {o.leading_kind})")
    if verbose:
        lines.append("thresholds: " + ", ".join(f"{k}={v}" for k, v in c.thresholds.items()))
        return "\n".join(_wrapped(line, first=n == 0, verbose=True) for n, line in enumerate(lines))
    rows = [_wrapped(line, first=n == 0, verbose=False) for n, line in enumerate(lines)]
    if sum(r.count("\n") + 1 for r in rows) > PRINT_LINES:  # one row each: at most 10 lines
        rows = [rows[0], *(_wrapped(line, first=False, verbose=False, rows=1) for line in lines[1:])]
    hint = "  (c.explain() adds the thresholds and the full decision trail)"
    if sum(r.count("\n") + 1 for r in rows) < PRINT_LINES:
        rows.append(hint)
    return "\n".join(rows)

def _exponent_line(c, verbose: bool = True) -> str:
    """The largest exponent with its standard error and, after ``verify=True``, what the runs with h/2 and
    twice the transient changed and the error with that included (``Verification.lle_total_error``)."""
    error = f" +- {c.lle_error:.2g} (standard error)"
    if c.lle_method == "floquet":  # exact for the RK4 map: no error to give
        error, method = "", f"Floquet multipliers of the orbit; the twin gives {c.lle_twin:.6g}"
    elif c.lle_method == "twin":
        method = "twin method"
    else:
        method = f"{c.lle_method}; the twin gives {c.lle_twin:.6g}"
    line = (f"  largest exponent {c.lle:.6g}{error} per unit time ({method}), {c.lle_per_period:.6g} per period")
    if not verbose:
        line = line.replace(" (standard error)", "")
    v = c.verification
    if v is not None and verbose:
        line += (f"; h/2 and 2x transient change it by up to {v.lle_sensitivity:.2g}: +- {v.lle_total_error:.2g} "
                 "with that")
    return line

def _k01_note(c) -> str:
    if c.status == "ok" and np.isnan(c.k01):
        return (f" (not run: the window holds {c.base_sections.shape[0]} section samples, fewer than the "
                f"{MIN_SAMPLES} it needs)")
    return ""
