"""Seconds per right-hand side of the general contact engine (issue 9).

Run:  python benchmarks/contact_cost.py [--quick]

The same tables as ``multifric bench contacts`` (multifric.contact.bench):
(1) against the number of independent spheres rolling on one plane (1, 10,
100): each body is its own island, so the cost per sphere should stay flat;
(2) against the number of feet of one composite (a stool on 1-8 spherical
feet on an incline; 2+ sticking feet are redundant).  Each point: the mode is
set by the engine's own mode search at t = 0, then ``_Model.rhs`` is called
repeatedly from Python; median of 5 repeats.  Numpy timings: compare ratios.
"""

import sys

from multifric.contact.bench import feet, islands, markdown


def main(quick=False):
    recs = islands(quick) + feet(quick)
    print(markdown(recs))
    return recs


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
