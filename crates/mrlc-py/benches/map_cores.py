"""A 100 x 100 (kp, kd) map from Python uses every core (issue 16: both of
a 2-core machine): times `mrlc.map` and reads, from /proc (Linux), the CPU
time of each thread the map started, while a Python thread keeps running
beside it (the interpreter is released).

    python crates/mrlc-py/benches/map_cores.py [COUNT]   # COUNT x COUNT points, default 100
"""

import os
import sys
import threading
import time

import mrlc

TICKS = os.sysconf("SC_CLK_TCK")


def cpu_s(tid):
    try:
        with open(f"/proc/self/task/{tid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / TICKS  # utime + stime
    except OSError:
        return None


def main():
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    before = set(os.listdir("/proc/self/task"))
    workers = {}
    done = threading.Event()
    ticks = [0]

    def watch():
        while not done.is_set():
            ticks[0] += 1
            for tid in set(os.listdir("/proc/self/task")) - before:
                t = cpu_s(tid)
                if t is not None:
                    workers[tid] = max(workers.get(tid, 0.0), t)
            done.wait(0.05)

    watcher = threading.Thread(target=watch)
    watcher.start()
    own = str(threading.get_native_id())
    start, cpu0 = time.perf_counter(), os.times()
    m = mrlc.map(mrlc.Preset.paper(), x=("kp", 0, 1.2, count), y=("kd", 0, 0.05, count), t_end=100.0)
    wall, cpu1 = time.perf_counter() - start, os.times()
    done.set()
    watcher.join()
    workers.pop(str(watcher.native_id), None)
    workers.pop(own, None)
    process_cpu = (cpu1.user - cpu0.user) + (cpu1.system - cpu0.system)
    print(f"{count} x {count} map: {m['points']} points in {wall:.1f} s wall, {process_cpu:.1f} s CPU "
          f"({process_cpu / wall:.2f} cores busy on average; {os.cpu_count()} cores)")
    shares = sorted(workers.values(), reverse=True)
    print(f"worker threads: {len(shares)}, CPU s each: {', '.join(f'{s:.1f}' for s in shares[:8])}")
    print(f"the Python watcher thread ran {ticks[0]} times during the map")


if __name__ == "__main__":
    main()
