"""One time-to-score trial, every 2 s: the ball, the robot, its heading, the behaviour's state
and the skill it asks for (issue 11; how docs/results.md, "Where A5's time goes", traced the
endgame of a ball that arrives outside the posts).

    python docs/results/issue11/time/trace.py library/agents/A5.agent 3074 [--every 2] [--from 50]
"""

import argparse

from skilldsl.tasks.score import PATH_PERIOD, _scoring, run_trial


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("agent")
    ap.add_argument("seed", type=int)
    ap.add_argument("--every", type=float, default=2.0, help="seconds between lines")
    ap.add_argument("--from", dest="start", type=float, default=0.0, help="first time printed (s)")
    a = ap.parse_args(argv)
    agent, world, factory, kicks = _scoring(a.agent, False)
    said = []

    def fac(s, v=None):
        beh = factory(s, v)
        decide = beh.decide

        def watch(view):
            want = decide(view)
            said.append((view.time, beh.state, want))
            return want
        beh.decide = watch
        return beh

    r = run_trial(agent, world, fac, a.seed, kick_skills=kicks, record_paths=True)
    print(f"seed {a.seed}: {r.outcome} at {r.time_s:.1f} s, {r.falls} fall(s)")
    j = 0
    step = max(1, int(round(a.every / PATH_PERIOD)))
    for i in range(0, len(r.ball_path), step):
        t = i * PATH_PERIOD
        while j < len(said) - 1 and said[j + 1][0] <= t:
            j += 1
        if t + 1e-9 < a.start or not said:
            continue
        bx, by = r.ball_path[i]
        x, y, yaw = r.path[i]
        print(f"{t:6.1f} s  ball {bx:+.2f},{by:+.2f}  robot {x:+.2f},{y:+.2f} heading {yaw:+6.1f}  "
              f"{said[j][1]:9s} {said[j][2]}")


if __name__ == "__main__":
    main()
