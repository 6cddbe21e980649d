"""The paper's Omega ranges (its regime table, Figs. 4-7): a sweep of Omega on [0.01, 5].

Model: the curve-face gear, preset 'paper'. 120 log-spaced Omega values (quick: 10), continuation up and
down, every point classified. Writes omega_sweep.csv/.json (every row), omega_sweep_vs_paper.csv (the
paper's label beside nldyn's), regime_table.csv, boundaries.csv and the bifurcation diagram, the regime
strip and the exponent against Omega (figures/).

    python studies/omega_ranges.py [--quick] [--out DIR]

About 1.5 min on 2 cores; --quick about 10 s.
"""

from nldyn.reproduce import studies


def main(argv=None):
    return studies.main("omega_ranges", __doc__, studies.omega_ranges, argv)


if __name__ == "__main__":
    main()
