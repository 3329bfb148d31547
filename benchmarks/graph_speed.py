"""How fast the agent-graph front end is: load + check an agent, route queries, drawings.

    python benchmarks/graph_speed.py [AGENT] [--repeat N]

Prints one line per figure. No simulator involved; the skill files are parsed on every load
except the library index, which is cached per process (as in `skilldsl graph check`).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time


def timed(fn, repeat):
    out = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return statistics.median(out)


def main() -> int:
    from skilldsl.resources import library_path
    ap = argparse.ArgumentParser()
    ap.add_argument("agent", nargs="?", default=str(library_path("agents", "A4.agent")))
    ap.add_argument("--repeat", type=int, default=20)
    args = ap.parse_args()

    t = time.perf_counter()
    res = subprocess.run([sys.executable, "-m", "skilldsl", "graph", "check", args.agent], capture_output=True, text=True)
    cold = time.perf_counter() - t
    print(f"skilldsl graph check (fresh process, exit {res.returncode}): {cold * 1000:.0f} ms")

    from skilldsl.graph import check, load_agent, next_skill, route_table
    from skilldsl.graph.render import render
    load_agent(args.agent)      # warm the library index
    print(f"load_agent + check (warm, median of {args.repeat}): "
          f"{timed(lambda: check(load_agent(args.agent)), args.repeat) * 1000:.1f} ms")
    agent = load_agent(args.agent)
    print(f"agent: {agent.name}, {len(agent.nodes)} skills, {len(agent.edges)} transitions")
    pairs = [(a, b) for a in agent.nodes for b in agent.nodes]
    n = 0
    t = time.perf_counter()
    while time.perf_counter() - t < 0.5:
        for a, b in pairs:
            next_skill(agent, a, b)
        n += len(pairs)
    dt = time.perf_counter() - t
    print(f"next_skill (BFS per query): {dt / n * 1e6:.1f} us per query ({n} queries)")
    print(f"route_table (all {len(pairs)} pairs): {timed(lambda: route_table(agent), args.repeat) * 1000:.2f} ms")
    for fmt in ("dot", "mermaid", "md", "html"):
        print(f"render --format {fmt}: {timed(lambda: render(agent, fmt), max(3, args.repeat // 4)) * 1000:.1f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
