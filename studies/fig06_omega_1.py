"""Fig. 6 of Lin, Liu & Gu (2014): the response at Omega = 1 (the paper says: nine-cycle, irregular within each cycle).

Model: the curve-face gear, preset 'paper' (docs/reproduction.md), Omega = 1, every other parameter at
the preset's value. Writes figures/fig06.png (u against tau from rest, the steady response, the phase
portrait, the exponent's convergence, the Poincare sections and the decision trail) and fig06.csv
(label, cycles, loops, exponents with error, K, contact, and the label under h/2 and 2x transient).

    python studies/fig06_omega_1.py [--quick] [--out DIR]

About 5-15 s on 2 cores (the h/2 and 2x-transient checks triple the work); --quick (no checks, a
60-period window) about 2-5 s after the kernels are compiled.
"""

from nldyn.reproduce import studies


def main(argv=None):
    return studies.main("fig06_omega_1", __doc__, studies.figure("fig06"), argv)


if __name__ == "__main__":
    main()
