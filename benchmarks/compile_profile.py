"""Where numba's first-run compile time goes (issue 13): each compiled function's own
compile time (exclusive of the functions it compiles on the way) and inclusive time,
from numba's ``numba:compile`` events, for one multifric command.

Run with an empty cache, e.g.:
    rm -rf /tmp/nc && NUMBA_CACHE_DIR=/tmp/nc python benchmarks/compile_profile.py run sphere
The table goes to stderr, sorted by exclusive time (top 25), after the command's own output.

``--statements`` (first argument) adds the numba IR statements each function had when
numba typed it (after its ``inline="always"`` callees were copied in, so a helper
inlined at k call sites counts k times) and their total: numba's compile work is
roughly proportional to it (``benchmarks/numba_op_cost.py``: a few ms per statement).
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


def _count_statements():
    """Count the IR statements of every function numba types (per function name)."""
    from numba.core import typeinfer
    build = typeinfer.TypeInferer.build_constraint

    def counted(self):
        stmts[self.func_id.func_qualname] += sum(len(b.body) for b in self.blocks.values())
        return build(self)
    typeinfer.TypeInferer.build_constraint = counted


stmts = collections.Counter()


def main(argv):
    statements = bool(argv) and argv[0] == "--statements"
    if statements:
        argv = argv[1:]
        _count_statements()
    ev.register("numba:compile", _Listener())
    from multifric import cli
    t0 = time.process_time()
    try:
        cli.main(argv)
    except SystemExit:
        pass
    print(f"CPU total {time.process_time() - t0:.2f} s (imports after numba's included)",
          file=sys.stderr)
    print("  excl s   incl s  compiles  " + ("statements  " if statements else "") + "function",
          file=sys.stderr)
    for k, v in sorted(excl.items(), key=lambda x: -x[1])[:25]:
        n = f"{stmts.get(k, 0):10d}  " if statements else ""
        print(f"{v:8.2f} {incl[k]:8.2f}  x{cnt[k]:<7d} {n}{k}", file=sys.stderr)
    if statements:
        print(f"typed IR statements in all: {sum(stmts.values())}", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:] or ["run", "sphere"])
