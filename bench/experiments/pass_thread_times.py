#!/usr/bin/env python3
"""Experiment (2026-12-25, docs/performance.md, "How evenly the two threads share a step"):
summarise the per-thread pass times that a build with pass_thread_times.patch prints, against
the run's wall time: how much of it the slower thread's share of each pass costs over an even
split (what perfect balancing would save).

    git worktree add /tmp/probe HEAD && cd /tmp/probe &&
      git apply bench/experiments/pass_thread_times.patch &&
      cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build --target sphdrop -j2
    OMP_NUM_THREADS=2 build/app/sphdrop run examples/fig1-adke-d3.json --out /tmp/p \
      --set time.steps=6000 --set output.frames=false --quiet 2>/tmp/p.err
    bench/experiments/pass_thread_times.py /tmp/p.err /tmp/p/run.json
"""
import json
import re
import sys

times, wall = sys.argv[1], json.load(open(sys.argv[2]))["summary"]["wall_seconds"]
slower = mean = 0.0
ratios = []
for line in open(times):
    m = re.match(r"pass (.*) width (\d+): thread 0 ([\d.]+) s, thread 1 ([\d.]+) s", line)
    if not m:
        continue
    t0, t1 = float(m.group(3)), float(m.group(4))
    slower += max(t0, t1)
    mean += (t0 + t1) / 2
    ratios.append(f"{m.group(1)} {m.group(2)}: {t1 / t0:.2f}")
print(f"wall {wall:.2f} s; pass bodies: slower thread {slower:.2f} s, mean {mean:.2f} s; "
      f"an even split would save {100 * (slower - mean) / wall:.1f} % of the wall time; "
      f"thread 1 / thread 0: {', '.join(ratios)}")
