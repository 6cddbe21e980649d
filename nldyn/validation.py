"""``nldyn validate``: the analysers against reference values from the literature.

Each :class:`Case` runs nldyn on a problem with a known answer and compares with the stated tolerance.
``run_all()`` returns one :class:`Outcome` per case; the CLI prints them as a table and exits non-zero if any
fails. The test suite runs the same cases.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd
from numba import njit

from .analysis.deciding.classify import classify
from .analysis.measuring.lyapunov import lyapunov, lyapunov_spectrum
from .models import duffing, linear_oscillator, lorenz, spur_gear
from .models.curve_face_gear import curve_face_gear
from .models.linear_oscillator import steady_state
from .system import ForcedSystem
from .trajectory import simulate


# --- reference systems that are not shipped models ------------------------------------------------------
@njit(cache=True)
def two_tone_rhs(t, u, p, du):
    """x'' + 2 zeta x' + x = cos(t) + cos(golden t): forced at two incommensurate frequencies."""
    du[0] = u[1]
    du[1] = -2.0 * p[0] * u[1] - u[0] + math.cos(t) + math.cos(1.6180339887498949 * t)


@njit(cache=True)
def two_tone_jac(t, u, p, J):
    J[0, 0], J[0, 1], J[1, 0], J[1, 1] = 0.0, 1.0, -1.0, -2.0 * p[0]


def two_tone_period(p):
    return 2 * math.pi  # sectioned at the first frequency


def two_tone() -> ForcedSystem:
    return ForcedSystem(name="two-tone", rhs=two_tone_rhs, jac=two_tone_jac, dim=2, defaults={"zeta": 0.1},
                        period=two_tone_period)


NO_SEPARATION = dict(alpha=0.0, zeta=0.06, b=20.0, F_mean=1.99, e_amp=10.0)
"""docs/gear_model.md's no-separation check on the spur-gear oscillator: kappa = 1, constant load, STE only."""


def steady_range(Omega: float) -> tuple[float, float, object]:
    """(min, max) of u over the last 10 periods of 150, and the trajectory, for NO_SEPARATION at Omega."""
    spur = spur_gear()
    traj = simulate(spur, spur.params(Omega=Omega, **NO_SEPARATION), periods=150, u0=[22.0, 0.0])
    tail = traj.u[traj.t > traj.t[-1] - 10 * traj.plan.period, 0]
    return float(tail.min()), float(tail.max()), traj


# --- the cases ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Case:
    """A reference problem: ``run()`` returns the obtained value; ``check(obtained)`` says whether it is
    within ``tolerance`` of ``expected``."""

    name: str
    expected: str
    source: str
    tolerance: str
    run: Callable[[], object]
    check: Callable[[object], bool]


@dataclass(frozen=True)
class Outcome:
    case: Case
    obtained: object
    passed: bool
    seconds: float
    error: str = ""


def _near(expected: float, rel: float = 0.0, abs_: float = 0.0):
    return lambda x: bool(np.all(np.abs(np.asarray(x, dtype=float) - expected) <= max(abs_, rel * abs(expected))))


def _lorenz(method: str) -> float:
    return lyapunov(lorenz(), method=method, dt=0.005, duration=1500.0).value


def _linear_steady() -> float:
    lin = linear_oscillator()
    p = lin.params(zeta=0.05, omega_n=1.0, omega=0.8)
    traj = simulate(lin, p, periods=400, steps_per_period=512)
    exact = steady_state(p, traj.section_t[-50:])
    return float(np.abs(traj.section[-50:] - exact).max() / np.abs(exact).max())


def _linear_exponents() -> list[float]:
    lin = linear_oscillator()
    p = lin.params(zeta=0.05, omega_n=1.0, omega=0.8)
    window = classify(lin, p, periods=400, refine=False)  # the window's estimates
    return [window.lle, window.lle_twin, classify(lin, p, periods=400).lle]  # and the orbit's Floquet value


def _duffing(gamma: float) -> str:
    d = duffing()
    c = classify(d, d.params(gamma=gamma))
    return f"{c.label}, lle {c.lle:.3g}, K {c.k01:.2f}"


def _sum(system_factory, **params) -> float:
    s = system_factory()
    return lyapunov_spectrum(s, s.params(**params), periods=100 if system_factory is spur_gear else 30).total


def _mathieu(eps: float) -> float:
    spur = spur_gear()
    p = spur.params(Omega=2.0, zeta=0.06, alpha=eps, b=0.0, F_mean=0.0, e_amp=0.0)
    return lyapunov(spur, p, u0=[1e-3, 0.0], transient=0, periods=300).value


def _two_tone() -> str:
    c = classify(two_tone(), periods=400)
    return f"{c.label}, closed-curve ratio {c.closed_curve:.3g}, K {c.k01:.2f}"


CASES: tuple[Case, ...] = (
    Case("Lorenz largest exponent (tangent)", "0.9056", "Sprott, Chaos and Time-Series Analysis (2003), Table A.3",
         "1 % relative", lambda: _lorenz("tangent"), _near(0.9056, rel=0.01)),
    Case("Lorenz largest exponent (twin)", "0.9056", "Sprott (2003), Table A.3", "1 % relative",
         lambda: _lorenz("twin"), _near(0.9056, rel=0.01)),
    Case("linear oscillator steady state (zeta 0.05, w 0.8, 512 steps)", "closed form, relative error 0",
         "x = F cos(wt - phi) / sqrt((wn^2 - w^2)^2 + (2 zeta wn w)^2)", "< 1e-8", _linear_steady,
         lambda e: e < 1e-8),
    Case("linear oscillator exponents (tangent, twin, Floquet)", "-0.05 = -zeta wn", "eigenvalues of the linear system",
         "0.1 % relative", _linear_exponents, _near(-0.05, rel=1e-3)),
    Case("sum rule, spur-gear backlash oscillator (b = 1)", "-0.1 = -2 zeta", "Liouville: trace of the Jacobian",
         "1e-6 absolute", lambda: _sum(spur_gear, b=1.0, zeta=0.05, e_amp=0.5), _near(-0.1, abs_=1e-6)),
    Case("sum rule, curve-face gear (Omega 0.8, I2 0.083)", "-0.12 = -2 zeta", "Liouville: trace of the Jacobian",
         "1e-6 absolute", lambda: _sum(curve_face_gear, Omega=0.8, I2=0.083), _near(-0.12, abs_=1e-6)),
    Case("Duffing gamma = 0.20", "period-1 (1 maximum)", "Jordan & Smith, Nonlinear ODEs, 4th ed. (2007), Sect. 13.3",
         "label and period", lambda: _duffing(0.20), lambda s: s.startswith("period-1 (1 maximum),")),
    Case("Duffing gamma = 0.28", "period-2 (2 maxima)", "Jordan & Smith (2007), Sect. 13.3", "label and period",
         lambda: _duffing(0.28), lambda s: s.startswith("period-2 (2 maxima),")),
    Case("Duffing gamma = 0.29", "period-4 (4 maxima)", "Jordan & Smith (2007), Sect. 13.3", "label and period",
         lambda: _duffing(0.29), lambda s: s.startswith("period-4 (4 maxima),")),
    Case("Duffing gamma = 0.50", "chaotic, lle > 0, K > 0.8", "Jordan & Smith (2007), Sect. 13.3", "label",
         lambda: _duffing(0.50), lambda s: s.startswith("chaotic") and float(s.split("K ")[1]) > 0.8),
    Case("two incommensurate forcing frequencies", "quasi-periodic", "a torus: no section period, no chaos",
         "label", _two_tone, lambda s: s.startswith("quasi-periodic")),
    Case("Mathieu, Omega 2, zeta 0.06, eps 0.22", "stable (lle < 0)",
         "threshold eps = 0.2399 (docs/gear_model.md; Nayfeh & Mook 1979, Sect. 5.2)", "sign",
         lambda: _mathieu(0.22), lambda x: x < 0),
    Case("Mathieu, Omega 2, zeta 0.06, eps 0.26", "unstable (lle > 0)", "threshold eps = 0.2399 (docs/gear_model.md)",
         "sign", lambda: _mathieu(0.26), lambda x: x > 0),
    Case("no-separation band at Omega 0.40", "u in [20.0883, 23.8917]", "b + F +- e1 Omega^2 / |1 - Omega^2 + "
         "2 i zeta Omega| (docs/gear_model.md)", "1e-3 absolute", lambda: list(steady_range(0.40)[:2]),
         lambda r: abs(r[0] - 20.0883) <= 1e-3 and abs(r[1] - 23.8917) <= 1e-3),
)


def run_case(case: Case) -> Outcome:
    start = time.perf_counter()
    try:
        value = case.run()
        passed = bool(case.check(value))
        return Outcome(case, value, passed, time.perf_counter() - start)
    except Exception as exc:  # noqa: BLE001 - a crashing case is a failed case, reported as such
        return Outcome(case, None, False, time.perf_counter() - start, f"{type(exc).__name__}: {exc}")


def run_all(cases=CASES) -> list[Outcome]:
    return [run_case(c) for c in cases]


def _show(x) -> str:
    if isinstance(x, float):
        return f"{x:.6g}"
    if isinstance(x, (list, tuple)):
        return "[" + ", ".join(_show(v) for v in x) + "]"
    return str(x)


def table(outcomes: list[Outcome]) -> pd.DataFrame:
    return pd.DataFrame([{"case": o.case.name, "expected": o.case.expected, "source": o.case.source,
                          "obtained": o.error or _show(o.obtained), "tolerance": o.case.tolerance,
                          "result": "pass" if o.passed else "FAIL", "seconds": round(o.seconds, 2)}
                         for o in outcomes])
