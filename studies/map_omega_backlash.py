"""Regime map Omega x backlash of the curve-face gear (preset 'paper'): where the paper's regimes move
when the backlash changes (Fig. 8 generalised).

24 log-spaced Omega values on [0.01, 5] x total backlash 2b in {10, 20, 40, 60, 100, 150} um (quick: 5 x
{20, 100}), continuation along Omega. Writes map_omega_backlash.csv/.json and figures/map_omega_backlash.png.

    python studies/map_omega_backlash.py [--quick] [--out DIR]

About 1 min on 2 cores; --quick about 5 s.
"""

from nldyn.reproduce import studies


def main(argv=None):
    return studies.main("map_omega_backlash", __doc__, studies.regime_map, argv)


if __name__ == "__main__":
    main()
