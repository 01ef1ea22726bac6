#!/usr/bin/env python3
"""Issue 28 (Python item 2): how soon `chiaro.soften` stops after Ctrl-C (bench/RESULTS.md).

    PYTHONPATH=build/python /usr/bin/python3 bench/soften_interrupt.py [sizes ...] [--rounds N]

For each size S (default 2048 4096): a 40-iteration pattern fitted at 256², softened once at
S x S to time a whole run, then `rounds` times softened again with SIGINT sent from a thread
at 40% of that time; prints the seconds from the signal to the KeyboardInterrupt (target
0.5 s).
"""
import os
import signal
import statistics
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
sizes = [int(a) for a in args] or [2048, 4096]

with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, "p.json")
    opt = chiaro.PatternOptimizer(width=256, max_iterations=40, seed=1)
    opt.run()
    opt.save(path)
    for size in sizes:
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
