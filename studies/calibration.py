"""Calibration of what the paper leaves unstated: which reading reproduces its regime table best?

The search (nldyn.calibrate through nldyn/reproduce/calibration.py) covers k on [1e-4, 0.3] (log), e1 on
[1, 100] um (log), I2 on [0.005, 1] kg m^2 (log), alpha_u on [14.5, 25] deg, the sign of the inertial
torque (as printed, kinematic, omitted), the input speed (coupled, fixed) and the radius convention. Each
reading is scored on 48 log-spaced plus 48 linearly spaced Omega values on [0.01, 5]; the best are
re-scored on 400-point log and linear grids the search never saw. This script re-scores the stored search
(shipped in nldyn/reproduce/data) and draws its sensitivity maps; to search again, run
``nldyn calibrate --model curve-face-gear --budget 500 --out DIR`` (docs/reproduction.md gives its time).

    python studies/calibration.py [--quick] [--out DIR]

About 40 s on 2 cores; --quick (re-scores the best reading on the search grids only) about 10 s.
"""

from nldyn.reproduce import studies


def main(argv=None):
    return studies.main("calibration", __doc__, studies.calibration, argv)


if __name__ == "__main__":
    main()
