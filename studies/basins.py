"""Where the gear is multistable: basins of attraction at 2b = 100 um, Omega = 2.2, and the attractors along Omega.

Model: the curve-face gear, preset 'paper', backlash 100 um. Computes the basins on a 200 x 200 grid of (u, v) at
Omega = 2.2 (quick: 24 x 24), checks every attractor by Newton and continues it in Omega to its folds, follows the
basin fractions along Omega = 1.8-2.6 from 400 random starts per value (quick: 3 values of 30), and the fractions
across Omega = 0.65-0.82 at the preset's own backlash. Writes basins_attractors.csv, basins_folds.csv,
basins_along.csv, basins_events.csv, basins_low_omega.csv, figures/basins.png and figures/basins_fractions.png.

    python studies/basins.py [--quick] [--out DIR]

About 2 min on 2 cores with the fast kernels compiled; --quick about 15 s.
"""

from nldyn.reproduce import studies


def main(argv=None):
    return studies.main("basins", __doc__, studies.basins, argv)


if __name__ == "__main__":
    main()
