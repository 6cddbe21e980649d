"""Shipped models compile once per machine: a second Python process loads the kernel from numba's cache."""

import json
import subprocess
import sys

PROBE = """
import json, time
t = time.perf_counter()
import nldyn
from nldyn.models import spur_gear
from nldyn._kernels.binding import kernels_for
s = spur_gear()
nldyn.simulate(s, s.params(Omega=0.7), periods=2)
k = kernels_for(s).integrate
literal = lambda key: any("Literal" in str(x) for x in key)
print(json.dumps({"literal_hits": sum(v for key, v in k.stats.cache_hits.items() if literal(key)),
                  "literal_misses": sum(v for key, v in k.stats.cache_misses.items() if literal(key)),
                  "cached": kernels_for(s).cached, "seconds": time.perf_counter() - t}))
"""


def _probe():
    done = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_second_process_hits_the_cache():
    # numba first probes the non-literal signature (`literally` then asks for the literal one): that probe
    # is counted as a miss but compiles nothing; the compiled specialisation must come from the cache.
    _probe()  # compiles if this machine has not yet
    warm = _probe()
    assert warm["cached"] and warm["literal_hits"] >= 1 and warm["literal_misses"] == 0
