"""Calibration of what the paper leaves unstated: which reading reproduces its regime table best?

Stage A crosses I2 (0.83, 0.083) x the sign of the inertial torque (as printed, kinematic, omitted) x the
input speed (coupled, fixed); stage B varies k (0.05, 0.15), e1 (5, 20 um), the radius convention (base
radii) and the mu formula (printed arctan) one at a time around the best of stage A. Each reading is
scored on 24 log-spaced Omega values on [0.01, 5] (quick: stage A reduced to 4 readings, 6 values): the
fraction agreeing with the paper (nldyn/reproduce/paper.py says how labels are compared) and the
boundaries found against 0.38, 0.96 and 3. Writes calibration.csv, best first. The best reading is the
model's 'paper' preset (nldyn/models/curve_face_gear.py, PRESETS).

    python studies/calibration.py [--quick] [--out DIR]

About 3 min on 2 cores; --quick about 15 s.
"""

from nldyn.reproduce import studies


def main(argv=None):
    return studies.main("calibration", __doc__, studies.calibration, argv)


if __name__ == "__main__":
    main()
