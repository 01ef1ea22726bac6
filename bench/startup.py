#!/usr/bin/python3
"""Round-robin start-up timing: each round runs every command once, in order, so load
changes hit all of them alike. Per command: median wall time and median CPU time
(user + sys of the child, from wait4), in ms."""
import os, sys, time, statistics, json

def run(argv):
    t = time.perf_counter()
    pid = os.fork()
    if pid == 0:
        fd = os.open("/dev/null", os.O_RDWR)
        os.dup2(fd, 0); os.dup2(fd, 1); os.dup2(fd, 2)
        try:
            os.execv(argv[0], argv)
        finally:
            os._exit(127)
    _, status, ru = os.wait4(pid, 0)
    wall = (time.perf_counter() - t) * 1000
    return wall, (ru.ru_utime + ru.ru_stime) * 1000, os.waitstatus_to_exitcode(status)

def main():
    rounds = int(sys.argv[1])
    cmds = json.loads(sys.argv[2])  # [[label, [argv...]], ...]
    wall = {l: [] for l, _ in cmds}
    cpu = {l: [] for l, _ in cmds}
    codes = {l: set() for l, _ in cmds}
    for _ in range(rounds):
        for label, argv in cmds:
            w, c, code = run(argv)
            wall[label].append(w); cpu[label].append(c); codes[label].add(code)
    print(f"{'command':44s} {'wall median':>12s} {'wall min':>9s} {'cpu median':>11s}  exit")
    for label, _ in cmds:
        print(f"{label:44s} {statistics.median(wall[label]):9.1f} ms {min(wall[label]):6.1f} ms "
              f"{statistics.median(cpu[label]):8.1f} ms  {sorted(codes[label])}")

main()
