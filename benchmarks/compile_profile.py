"""Where numba's first-run compile time goes (issue 13): each compiled function's own
compile time (exclusive of the functions it compiles on the way) and inclusive time,
from numba's ``numba:compile`` events, for one multifric command.

Run with an empty cache, e.g.:
    rm -rf /tmp/nc && NUMBA_CACHE_DIR=/tmp/nc python benchmarks/compile_profile.py run sphere
The table goes to stderr, sorted by exclusive time (top 25), after the command's own output.
"""
import collections
import sys
import time

from numba.core import event as ev

stack = []
incl = collections.defaultdict(float)
excl = collections.defaultdict(float)
cnt = collections.Counter()


class _Listener(ev.Listener):
    def on_start(self, e):
        stack.append([e.data["dispatcher"].py_func.__qualname__, time.perf_counter(), 0.0])

    def on_end(self, e):
        name, t0, child = stack.pop()
        dt = time.perf_counter() - t0
        incl[name] += dt
        excl[name] += dt - child
        cnt[name] += 1
        if stack:
            stack[-1][2] += dt


def main(argv):
    ev.register("numba:compile", _Listener())
    from multifric import cli
    t0 = time.process_time()
    try:
        cli.main(argv)
    except SystemExit:
        pass
    print(f"CPU total {time.process_time() - t0:.2f} s (imports after numba's included)",
          file=sys.stderr)
    print("  excl s   incl s  compiles  function", file=sys.stderr)
    for k, v in sorted(excl.items(), key=lambda x: -x[1])[:25]:
        print(f"{v:8.2f} {incl[k]:8.2f}  x{cnt[k]:<7d} {k}", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:] or ["run", "sphere"])
