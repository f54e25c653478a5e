"""Peak memory of a command and all its worker processes together (``/usr/bin/time -v`` gives one process's).

    python benchmarks/tree_memory.py [--every SECONDS] -- COMMAND ARGS...

Samples the process tree every 0.1 s: the sum of RSS (pages shared by forked workers counted once
per process), the sum of PSS (shared pages split between the processes: the honest total), the sum
of anonymous RSS (without pages of memory-mapped files, which the kernel can drop) and the sum of
anonymous PSS (both: the memory the build itself holds, each page a forked worker shares counted
once), and prints the peaks, the wall time and the CPU time (user + system of the command and its
waited-for children).
"""
from __future__ import annotations

import resource
import subprocess
import sys
import time

import psutil


def _fields(path: str, *names: str) -> list[int]:
    """The ``Name:  N kB`` lines of a /proc file, in bytes, in the order asked (0 if the process is gone)."""
    found = dict.fromkeys(names, 0)
    try:
        with open(path) as handle:
            for line in handle:
                name = line.split(":", 1)[0] + ":"
                if name in found:
                    found[name] = int(line.split()[1]) * 1024
    except OSError:
        pass
    return list(found.values())


def main(argv: list[str]) -> None:
    every = float(argv[argv.index("--every") + 1]) if "--every" in argv else 0.1
    command = argv[argv.index("--") + 1:]
    start = time.perf_counter()
    child = subprocess.Popen(command)
    root = psutil.Process(child.pid)
    peak_rss = peak_pss = peak_anon = peak_anon_pss = most = 0
    while child.poll() is None:
        try:
            tree = [root, *root.children(recursive=True)]
        except psutil.NoSuchProcess:
            break
        rss = pss = anon = anon_pss = 0
        for proc in tree:
            try:
                rss += proc.memory_info().rss
            except psutil.NoSuchProcess:
                continue
            both = _fields(f"/proc/{proc.pid}/smaps_rollup", "Pss:", "Pss_Anon:")
            pss, anon_pss = pss + both[0], anon_pss + both[1]
            anon += _fields(f"/proc/{proc.pid}/status", "RssAnon:")[0]
        peak_rss, peak_pss, most = max(peak_rss, rss), max(peak_pss, pss), max(most, len(tree))
        peak_anon, peak_anon_pss = max(peak_anon, anon), max(peak_anon_pss, anon_pss)
        time.sleep(every)
    wall = time.perf_counter() - start
    use = resource.getrusage(resource.RUSAGE_CHILDREN)
    print(f"exit {child.returncode}; wall {wall:.1f} s; CPU {use.ru_utime + use.ru_stime:.1f} s "
          f"(user {use.ru_utime:.1f} + sys {use.ru_stime:.1f}); peak sum RSS {peak_rss / 2**20:.0f} MiB, "
          f"peak sum PSS {peak_pss / 2**20:.0f} MiB, peak sum anonymous {peak_anon / 2**20:.0f} MiB, "
          f"peak sum anonymous PSS {peak_anon_pss / 2**20:.0f} MiB, largest one process {use.ru_maxrss / 1024:.0f} MiB; "
          f"up to {most} processes", file=sys.stderr)
    sys.exit(child.returncode)


if __name__ == "__main__":
    main(sys.argv[1:])
