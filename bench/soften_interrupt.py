#!/usr/bin/env python3
"""Issue 28 (Python item 2): how soon `chiaro.soften` stops after Ctrl-C (bench/RESULTS.md).

    PYTHONPATH=build/python /usr/bin/python3 bench/soften_interrupt.py [sizes ...] [--rounds N]
        [--cli build/bin/chiaro]

For each size S (default 2048 4096): a 40-iteration pattern fitted at 256², softened once at
S x S to time a whole run, then `rounds` times softened again with SIGINT sent from a thread
at 40% of that time; prints the seconds from the signal to the KeyboardInterrupt (target
0.5 s). With --cli CHIARO: the same for `CHIARO soften p.json --size SxS -o out.png` (audit
item 6), the signal at 20, 40, 60, 80 and 95% of a whole run (the last ones fall in the
PNG's writing); prints the seconds from the signal to the exit, its status (130) and
whether the folder is left as it was. Then (the writing's own rows, which a loaded machine's
timing cannot aim at) SIGINT 0, 100 and 250 ms after the PNG's temporary file appears, i.e.
inside its encoding.
"""
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time

import chiaro

args = sys.argv[1:]
rounds = 3
if "--rounds" in args:
    i = args.index("--rounds")
    rounds = int(args[i + 1])
    del args[i:i + 2]
cli = None
if "--cli" in args:
    i = args.index("--cli")
    cli = os.path.abspath(args[i + 1])
    del args[i:i + 2]
sizes = [int(a) for a in args] or [2048, 4096]


def cli_rounds(path, size, tmp):
    out = os.path.join(tmp, "out")
    os.makedirs(out, exist_ok=True)
    cmd = [cli, "soften", path, "--size", "%dx%d" % (size, size), "-q", "-o", os.path.join(out, "soft.png")]
    t0 = time.monotonic()
    subprocess.run(cmd, check=True)
    full = time.monotonic() - t0
    os.remove(os.path.join(out, "soft.png"))
    rows = []
    for at in [0.2, 0.4, 0.6, 0.8, 0.95]:
        p = subprocess.Popen(cmd)
        time.sleep(at * full)
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        rc = p.wait()
        rows.append("%.0f%%: %.3f s, exit %d, %s" % (100 * at, time.monotonic() - sent, rc,
                                                     "nothing left" if not os.listdir(out) else "left %s" % os.listdir(out)))
        for f in os.listdir(out):
            os.remove(os.path.join(out, f))
    print("CLI %d²: a whole soften %.2f s; SIGINT at %s" % (size, full, "; ".join(rows)), flush=True)
    rows = []
    for after in [0.0, 0.1, 0.25]:
        p = subprocess.Popen(cmd)
        while p.poll() is None and not any(".tmp-" in f for f in os.listdir(out)):
            time.sleep(0.002)
        time.sleep(after)
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        rc = p.wait()
        rows.append("+%.0f ms: %.3f s, exit %d, %s" % (1000 * after, time.monotonic() - sent, rc,
                                                      "nothing left" if not os.listdir(out) else "left %s" % os.listdir(out)))
        for f in os.listdir(out):
            os.remove(os.path.join(out, f))
    print("CLI %d²: SIGINT after the PNG's temporary file appears (in its writing) %s" % (size, "; ".join(rows)), flush=True)


with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, "p.json")
    opt = chiaro.PatternOptimizer(width=256, max_iterations=40, seed=1)
    opt.run()
    opt.save(path)
    for size in sizes:
        if cli:
            cli_rounds(path, size, tmp)
            continue
        t0 = time.monotonic()
        chiaro.soften(path, width=size, height=size)
        full = time.monotonic() - t0
        delays = []
        for _ in range(rounds):
            sent = [0.0]

            def interrupt():
                time.sleep(0.4 * full)
                sent[0] = time.monotonic()
                os.kill(os.getpid(), signal.SIGINT)

            t = threading.Thread(target=interrupt)
            t.start()
            try:
                chiaro.soften(path, width=size, height=size)
                delays.append(float("nan"))  # finished before the signal
            except KeyboardInterrupt:
                delays.append(time.monotonic() - sent[0])
            t.join()
        print("%d²: a whole soften %.2f s; stopped %s s after SIGINT (median %.3f)"
              % (size, full, ", ".join("%.3f" % d for d in delays), statistics.median(delays)), flush=True)
