"""Fig. 5 of Lin, Liu & Gu (2014): the response at Omega = 0.8 (the paper says: nine-cycle).

Model: the curve-face gear, preset 'paper' (docs/reproduction.md), Omega = 0.8, every other parameter at
the preset's value. Writes figures/fig05.png (u against tau from rest, the steady response, the phase
portrait, the exponent's convergence, the Poincare sections and the decision trail) and fig05.csv
(label, cycles, loops, exponents with error, K, contact, and the label under h/2 and 2x transient).

    python studies/fig05_omega_0p8.py [--quick] [--out DIR]

About 5-15 s on 2 cores (the h/2 and 2x-transient checks triple the work); --quick (no checks, a
60-period window) about 2-5 s after the kernels are compiled.
"""

from nldyn.reproduce import studies


def main(argv=None):
    return studies.main("fig05_omega_0p8", __doc__, studies.figure("fig05"), argv)


if __name__ == "__main__":
    main()
