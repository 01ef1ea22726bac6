#!/usr/bin/env python3
"""Issue 12 benchmarks of the Python module against the CLI (bench/RESULTS.md, "Issue 12 — Python").

    PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py build/bin/chiaro [rounds]

A/B alternately, `rounds` times each: (1) the same pattern optimisation (512x512, builtin
guide, 2 threads) from Python and from the CLI, iterations/s of the optimisation itself
(the CLI's from its --log elapsed_s); (2) 100 breeze frames to numpy from Python vs
`chiaro animate` writing PNG masks (wall time of each whole process); (3) `import chiaro`
vs `import OpenImageIO` (wall time of `python3 -c 'import X'`).
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

CLI = sys.argv[1]
ROUNDS = int(sys.argv[2]) if len(sys.argv) > 2 else 3
PY = "/usr/bin/python3"
ENV = dict(os.environ, PYTHONPATH=os.environ.get("PYTHONPATH", "build/python"))
ITER = 300

PY_PATTERN = f"""
import chiaro, sys
opt = chiaro.PatternOptimizer(width=512, height=512, seed=1, max_iterations={ITER}, threads=2)
opt.run()
print(opt.iterations / opt.elapsed_s)
opt.save(sys.argv[1], include_timing=False)
"""

PY_ANIMATE = """
import chiaro, sys
b = chiaro.Breeze(sys.argv[1], threads=2)
frames = [b.frame(n) for n in range(1, 101)]
"""


def timed(cmd):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, env=ENV)
    if p.returncode != 0:
        raise SystemExit(f"{cmd} failed: {p.stderr}")
    return time.perf_counter() - t0, p.stdout


def main():
    d = tempfile.mkdtemp()
    py_rate, cli_rate = [], []
    for _ in range(ROUNDS):
        _, out = timed([PY, "-c", PY_PATTERN, f"{d}/py.json"])
        py_rate.append(float(out))
        timed([CLI, "pattern", "--size", "512x512", "--seed", "1", "--max-iterations", str(ITER), "--threads", "2",
               "--no-timing", "-q", "-o", f"{d}/cli.json", "--log", f"{d}/log.csv"])
        last = open(f"{d}/log.csv").read().splitlines()[-1].split(",")
        cli_rate.append(int(last[0]) / float(last[1]))
    same = open(f"{d}/py.json", "rb").read() == open(f"{d}/cli.json", "rb").read()
    print(f"pattern 512x512, {ITER} iterations, 2 threads: python {statistics.median(py_rate):.1f} it/s "
          f"{[round(r, 1) for r in py_rate]}, CLI {statistics.median(cli_rate):.1f} it/s {[round(r, 1) for r in cli_rate]}; "
          f"ratio {statistics.median(py_rate) / statistics.median(cli_rate):.3f}; same bytes: {same}")

    py_anim, cli_anim = [], []
    for _ in range(ROUNDS):
        py_anim.append(timed([PY, "-c", PY_ANIMATE, f"{d}/cli.json"])[0])
        cli_anim.append(timed([CLI, "animate", f"{d}/cli.json", "--frames", "1-100", "--threads", "2", "--overwrite",
                               "-q", "-o", f"{d}/anim/m.####.png"])[0])
    print(f"animate 100 frames 512x512: python (to numpy) {statistics.median(py_anim):.2f} s "
          f"{[round(t, 2) for t in py_anim]}, CLI (PNG masks) {statistics.median(cli_anim):.2f} s "
          f"{[round(t, 2) for t in cli_anim]}; ratio {statistics.median(py_anim) / statistics.median(cli_anim):.3f}")

    imp_c, imp_o, bare = [], [], []
    for _ in range(max(ROUNDS, 5)):
        imp_c.append(timed([PY, "-c", "import chiaro"])[0])
        imp_o.append(timed([PY, "-c", "import OpenImageIO"])[0])
        bare.append(timed([PY, "-c", "pass"])[0])
    print(f"import chiaro {statistics.median(imp_c):.3f} s {[round(t, 3) for t in imp_c]}, import OpenImageIO "
          f"{statistics.median(imp_o):.3f} s {[round(t, 3) for t in imp_o]}, python3 -c pass {statistics.median(bare):.3f} s")


if __name__ == "__main__":
    main()
