"""Fig. 8 of Lin, Liu & Gu (2014): backlash at Omega = 0.8 (the paper: a larger backlash gives a larger
amplitude and a longer transient; a too large one, chaos).

Model: the curve-face gear, preset 'paper'. Classifies Omega = 0.8 for total backlash 2b = 10 ... 400 um
(quick: 20, 100, 300), writes backlash.csv (label, amplitude, transient, exponent, K, contact), the
responses at 2b = 20 and 100 um (figures/fig08_backlash_*.png) and prints whether each claim holds.

    python studies/fig08_backlash.py [--quick] [--out DIR]

About 20 s on 2 cores; --quick about 5 s.
"""

from nldyn.reproduce import studies


def main(argv=None):
    return studies.main("fig08_backlash", __doc__, studies.backlash, argv)


if __name__ == "__main__":
    main()
