"""Compare the friction laws on the sleeping top (sec. IV) and the sphere (sec. V).

Run:  python examples/compare_laws.py  [--out DIR]

Prints two tables: for each law its parameters, the scene's outputs
(delta(2 s) for the top; slip duration and contact path for the sphere),
the error against a reference (a two-phase run at eps_v = 1e-9 m/s for the
top, the closed form for the sphere), the number of phase switches, nfev,
steps and wall time.  The same is one command:

    multifric compare sleeping-top --laws classical,two-phase,continuous,rolling
    multifric compare sphere --eps-v 1e-3 1e-5 1e-7
"""

import argparse
import os

from multifric.compare import compare, markdown, write

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--out", help="also write DIR/<scene>.md and DIR/<scene>.json")
args = ap.parse_args()

runs = {
    # the top: classical (eps1 = 1e-6, eps2 = 2e-6 m/s), Ref. 6's switching at
    # 0.01 s output steps, two-phase at two eps_v, the continuous law, rolling
    "sleeping-top": dict(laws=["classical", "classical:switch_step=0.01", "two-phase",
                               "continuous:1e-3", "rolling"],
                         eps_v=[1e-3, 1e-7]),
    # the sphere: classical with two eps1, two-phase at three eps_v (Table 3)
    "sphere": dict(laws=["classical:1e-6", "classical:1e-4", "two-phase"],
                   eps_v=[1e-3, 1e-5, 1e-7]),
}

for scene, kw in runs.items():
    records = compare(scene, rtol=1e-9, atol=1e-9, **kw)
    print(markdown(records))
    if args.out:
        for path in write(records, json_path=os.path.join(args.out, f"{scene}.json"),
                          md_path=os.path.join(args.out, f"{scene}.md")):
            print(f"wrote {path}")
