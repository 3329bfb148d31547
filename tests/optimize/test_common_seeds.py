"""`common_seeds` (`--common-seeds`): every candidate of a generation runs the same trials (common
random numbers), so the search ranks candidates on the same noise; re-evaluations are unchanged."""

import json
from collections import defaultdict

import numpy as np
import pytest

from skilldsl.cli import main
from skilldsl.optimize import Interrupted, RunError, optimize
from skilldsl.optimize.harness import derive_seed
from skilldsl.tasks.quadratic import NoisyQuadratic

KW = dict(budget=96, popsize=6, avg=4, seed=5, workers=1, reeval_runs=4)


def _records(out):
    return [json.loads(line) for line in (out / "evaluations.jsonl").read_text().splitlines()]


def _clean(t, params):
    """The quadratic without its noise."""
    return NoisyQuadratic(n=t.n, optimum=t.optimum, width=t.width, noise=0.0).evaluate(params, 0).fitness


def test_every_candidate_of_a_generation_runs_the_same_trials(tmp_path):
    t = NoisyQuadratic(n=3)
    res = optimize(t, t.space(), out=tmp_path / "crn", common_seeds=True, **KW)
    search = [r for r in _records(tmp_path / "crn") if r["phase"] == "search"]
    assert len(search) == 96
    seeds = defaultdict(set)
    for r in search:
        seeds[(r["gen"], r["run"])].add(r["seed"])
        assert r["seed"] == derive_seed(5, 5, r["gen"], r["run"])
    assert all(len(s) == 1 for s in seeds.values())                        # one trial per (generation, run)
    assert len({s for v in seeds.values() for s in v}) == 4 * 4            # new trials every generation
    # the default run gives every evaluation its own seed; the re-evaluations are the same in both
    optimize(t, t.space(), out=tmp_path / "own", **KW)
    own = _records(tmp_path / "own")
    assert len({r["seed"] for r in own if r["phase"] == "search"}) == 96
    for phase in ("seed", "final"):
        assert ([r["seed"] for r in own if r["phase"] == phase]
                == [r["seed"] for r in _records(tmp_path / "crn") if r["phase"] == phase])
    assert res.summary["common_seeds"] is True
    assert "common_seeds" not in json.loads((tmp_path / "own" / "summary.json").read_text())


def test_with_common_seeds_the_ranking_in_a_generation_is_the_noise_free_one(tmp_path):
    """The quadratic's noise depends on the seed alone: on common trials it cancels between
    candidates, so each generation's candidates rank as the noise-free function ranks them. On
    their own trials, with noise as large as the differences, they do not."""
    t = NoisyQuadratic(n=3, noise=3.0)

    def rankings(out, **kw):
        optimize(t, t.space(), out=out, **KW, **kw)
        per = defaultdict(lambda: defaultdict(list))
        for r in _records(out):
            if r["phase"] == "search":
                per[r["gen"]][r["cand"]].append((r["fitness"], _clean(t, r["params"])))
        same = []
        for cands in per.values():
            noisy = [np.mean([f for f, _ in v]) for _, v in sorted(cands.items())]
            clean = [v[0][1] for _, v in sorted(cands.items())]
            same.append(list(np.argsort(noisy)) == list(np.argsort(clean)))
        return same

    assert all(rankings(tmp_path / "crn", common_seeds=True))
    assert not all(rankings(tmp_path / "own"))


def test_resume_keeps_the_setting_and_refuses_another(tmp_path):
    ref = optimize(NoisyQuadratic(), NoisyQuadratic().space(), common_seeds=True, **KW)
    task = NoisyQuadratic(interrupt_at=4 + 2 * 24 + 9)          # in the middle of generation 3
    with pytest.raises(Interrupted):
        optimize(task, task.space(), out=tmp_path / "r", common_seeds=True, **KW)
    with pytest.raises(RunError, match="common_seeds"):
        optimize(task, task.space(), out=tmp_path / "r", resume=True, **KW)
    resumed = optimize(task, task.space(), out=tmp_path / "r", resume=True, common_seeds=True, **KW)
    assert resumed.summary["params"] == pytest.approx(ref.summary["params"])
    assert resumed.summary["final"]["mean"] == pytest.approx(ref.summary["final"]["mean"])


def test_the_command_takes_the_option_and_records_it(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["optimize", "library/agents/A0.agent", "--skill", "WalkFront_S", "--budget", "4", "--popsize", "2",
               "--avg", "2", "--cap", "3", "--reeval", "1", "--common-seeds", "--workers", "1", "-q", "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    assert json.loads((out / "summary.json").read_text())["common_seeds"] is True
    assert "--common-seeds" in (out / "command.txt").read_text()
    search = [r for r in _records(out) if r["phase"] == "search"]
    assert len(search) == 4 and len({r["seed"] for r in search}) == 2


def test_generations_in_which_every_candidate_ties_are_counted(tmp_path, capsys):
    """A parameter that changes nothing on the trials (a skill the agent does not play there):
    on common trials every candidate of a generation scores the same, and the summary and the
    printout say how many generations told the search nothing."""
    flat = NoisyQuadratic(n=3, width=1e12)          # the parameters move the fitness by ~1e-20
    res = optimize(flat, flat.space(), out=tmp_path / "flat", common_seeds=True, **KW)
    assert res.summary["tied_generations"] == res.summary["generations"] == 4
    live = NoisyQuadratic(n=3)
    assert optimize(live, live.space(), out=tmp_path / "live", common_seeds=True, **KW).summary["tied_generations"] == 0
    # without common seeds every candidate has its own noise: nothing to count, no key
    assert "tied_generations" not in optimize(flat, flat.space(), out=tmp_path / "own", **KW).summary
    from skilldsl.commands.optimize import tied_note
    assert tied_note(res.summary).startswith("4 of 4 generation(s) tied: every candidate scored the same")


# -- the seed on each generation's trials (seed_reference, on by default with common seeds) --

def test_the_seed_runs_on_each_generations_trials_and_the_curve_pairs_against_it(tmp_path):
    """With common seeds the seed also runs on each generation's trials: the quadratic's noise is
    the trial's alone, so the curve's paired columns are the noise-free differences exactly, while
    the generation means themselves move with the draw."""
    t = NoisyQuadratic(n=3, noise=3.0)
    res = optimize(t, t.space(), out=tmp_path / "crn", common_seeds=True, **KW)
    recs = _records(tmp_path / "crn")
    ref = [r for r in recs if r["phase"] == "reference"]
    assert len(ref) == 4 * 4                                    # avg runs in each of the 4 generations
    seed_values = t.space().mapping(t.space().defaults)
    for r in ref:
        assert r["seed"] == derive_seed(5, 5, r["gen"], r["run"]) and r["params"] == pytest.approx(seed_values)
    assert res.summary["evaluations"] == 96 and res.summary["reference_evaluations"] == 16
    assert res.summary["seed_reference"] is True
    clean_seed = _clean(t, seed_values)
    for g, row in enumerate(res.curve):
        cands = defaultdict(list)
        for r in recs:
            if r["phase"] == "search" and r["gen"] == g:
                cands[r["cand"]].append(_clean(t, r["params"]))
        clean = [v[0] for _, v in sorted(cands.items())]
        assert row["mean_minus_seed"] == pytest.approx(np.mean(clean) - clean_seed, abs=1e-9)
        assert row["best_minus_seed"] <= max(clean) - clean_seed + 1e-9
        assert row["mean_minus_seed_stderr"] == pytest.approx(0.0, abs=1e-9)
    header = (tmp_path / "crn" / "curve.csv").read_text().splitlines()[0].split(",")
    assert {"seed_ref", "mean_minus_seed", "mean_minus_seed_stderr", "best_minus_seed"} <= set(header)


def test_the_reference_is_not_told_to_the_search(tmp_path):
    """The same search with and without the seed's runs: the same candidates and the same answer."""
    t = NoisyQuadratic(n=3, noise=3.0)
    with_ref = optimize(t, t.space(), out=tmp_path / "ref", common_seeds=True, **KW)
    without = optimize(t, t.space(), out=tmp_path / "none", common_seeds=True, seed_reference=False, **KW)
    search = [[r["params"] for r in _records(tmp_path / d) if r["phase"] == "search"] for d in ("ref", "none")]
    assert search[0] == search[1]
    assert with_ref.summary["params"] == without.summary["params"]
    assert not [r for r in _records(tmp_path / "none") if r["phase"] == "reference"]
    assert "reference_evaluations" not in without.summary and without.summary["seed_reference"] is False
    assert "mean_minus_seed" not in (tmp_path / "none" / "curve.csv").read_text()
    # without common seeds there is nothing to pair with: no reference whatever is asked
    own = optimize(t, t.space(), out=tmp_path / "own", seed_reference=True, **KW)
    assert not [r for r in _records(tmp_path / "own") if r["phase"] == "reference"]
    assert "seed_reference" not in own.summary


def test_a_run_interrupted_among_the_seeds_runs_resumes_to_the_same_end(tmp_path):
    ref = optimize(NoisyQuadratic(), NoisyQuadratic().space(), common_seeds=True, **KW)
    # 4 seed runs, 2 generations of 24 + 4, then 24 candidates and 2 of the seed's runs of generation 3
    task = NoisyQuadratic(interrupt_at=4 + 2 * 28 + 26)
    with pytest.raises(Interrupted):
        optimize(task, task.space(), out=tmp_path / "r", common_seeds=True, **KW)
    state = json.loads((tmp_path / "r" / "checkpoint.json").read_text())
    assert state["gen"] == 2 and 24 < len(state["partial"]["search"]) < 28     # among the seed's runs
    resumed = optimize(task, task.space(), out=tmp_path / "r", resume=True, common_seeds=True, **KW)
    assert resumed.summary["params"] == pytest.approx(ref.summary["params"])
    assert [r["mean_minus_seed"] for r in resumed.curve] == pytest.approx([r["mean_minus_seed"] for r in ref.curve])
    assert len([r for r in _records(tmp_path / "r") if r["phase"] == "reference"]) == 16


def test_a_run_begun_without_the_reference_resumes_without_it(tmp_path):
    """A checkpoint written before the option existed has no seed_reference: the run goes on as
    it began, with no reference runs, and is not refused."""
    task = NoisyQuadratic(interrupt_at=4 + 24 + 5)
    with pytest.raises(Interrupted):
        optimize(task, task.space(), out=tmp_path / "r", common_seeds=True, **KW)
    cp = tmp_path / "r" / "checkpoint.json"
    state = json.loads(cp.read_text())
    del state["seed_reference"]
    for row in state["curve"]:
        for k in [k for k in row if "seed" in k or k == "reference_evaluations"]:
            del row[k]
    state.pop("reference_evals", None)
    state["partial"] = {}
    cp.write_text(json.dumps(state))
    # the log's reference lines of generation 1 would be the old run's: drop them with the checkpoint's digest
    log = tmp_path / "r" / "evaluations.jsonl"
    kept = b"".join(line for line in log.read_bytes().splitlines(keepends=True) if b'"reference"' not in line)
    import hashlib
    log.write_bytes(kept)
    state["log_bytes"], state["log_sha256"] = len(kept), hashlib.sha256(kept).hexdigest()
    cp.write_text(json.dumps(state))
    res = optimize(task, task.space(), out=tmp_path / "r", resume=True, common_seeds=True, **KW)
    assert res.summary["seed_reference"] is False
    assert not [r for r in _records(tmp_path / "r") if r["phase"] == "reference"]
    assert all("mean_minus_seed" not in r for r in res.curve)


def test_the_curve_draws_the_paired_panel(tmp_path):
    from skilldsl.optimize.outputs import curve_figure
    t = NoisyQuadratic(n=3)
    res = optimize(t, t.space(), out=tmp_path / "crn", common_seeds=True, **KW)
    fig = curve_figure(res.curve, unit="u")
    titles = [a.get_title() for a in fig.axes]
    assert any("against the seed" in s for s in titles)
    panel = next(a for a in fig.axes if "against the seed" in a.get_title())
    assert {t.get_text() for t in panel.get_legend().get_texts()} == {"best of generation", "population mean", "the seed"}
    plain = optimize(t, t.space(), out=tmp_path / "own", **KW)
    assert not any("against the seed" in a.get_title() for a in curve_figure(plain.curve).axes)
    assert (tmp_path / "crn" / "curve.png").stat().st_size > 0


def test_the_command_takes_no_seed_reference(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["optimize", "library/agents/A0.agent", "--skill", "WalkFront_S", "--budget", "4", "--popsize", "2",
               "--avg", "2", "--cap", "3", "--reeval", "1", "--common-seeds", "--no-seed-reference", "--workers", "1",
               "-q", "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    assert "--no-seed-reference" in (out / "command.txt").read_text()
    assert not [r for r in _records(out) if r["phase"] == "reference"]


def test_a_checkpoint_with_a_bad_reference_flag_is_refused(tmp_path):
    from skilldsl.optimize import checkpoint as ckpt
    task = NoisyQuadratic(interrupt_at=4 + 30)
    with pytest.raises(Interrupted):
        optimize(task, task.space(), out=tmp_path / "r", common_seeds=True, **KW)
    cp = tmp_path / "r" / "checkpoint.json"
    state = json.loads(cp.read_text())
    state["seed_reference"] = "yes"
    cp.write_text(json.dumps(state))
    with pytest.raises(ckpt.CheckpointError, match="seed_reference"):
        ckpt.load(cp)


def test_the_trials_share_of_a_runs_variance_says_what_common_seeds_buy(tmp_path):
    """The quadratic's noise is the trial's alone: with noise far above the candidates' spread the
    trial decides nearly all of a run (share near 1); with no noise it decides nothing (0); with
    every candidate tied nothing can be told. Only common-seeds runs report it."""
    from skilldsl.optimize.harness import trial_share
    loud = optimize(NoisyQuadratic(n=3, noise=50.0), NoisyQuadratic(n=3).space(), out=tmp_path / "loud",
                    common_seeds=True, **KW)
    quiet = optimize(NoisyQuadratic(n=3, noise=0.0), NoisyQuadratic(n=3).space(), out=tmp_path / "quiet",
                     common_seeds=True, **KW)
    assert loud.summary["trial_share"] > 0.9
    assert quiet.summary["trial_share"] == pytest.approx(0.0, abs=1e-9)
    assert all(r["trial_share"] is not None for r in loud.curve)
    assert "trial_share" in (tmp_path / "loud" / "curve.csv").read_text().splitlines()[0]
    flat = NoisyQuadratic(n=3, width=1e12, noise=0.0)
    assert "trial_share" not in optimize(flat, flat.space(), out=tmp_path / "flat", common_seeds=True, **KW).summary
    own = optimize(NoisyQuadratic(n=3), NoisyQuadratic(n=3).space(), out=tmp_path / "own", **KW)
    assert "trial_share" not in own.summary and "trial_share" not in (tmp_path / "own" / "curve.csv").read_text()
    # by hand: two candidates, two trials; the trials differ by 10, the candidates by 2 on each
    per = [[{"fitness": 0.0}, {"fitness": 10.0}], [{"fitness": 2.0}, {"fitness": 12.0}]]
    within, trial = 2.0, 50.0 - 2.0 / 2               # variances: across candidates in a trial, of the trial means
    assert trial_share(per, -1.0) == pytest.approx(trial / (trial + within))
    assert trial_share([[{"fitness": 1.0}, {"fitness": 1.0}]], -1.0) is None      # one candidate


def test_the_printout_says_what_the_common_trials_share(tmp_path, capsys):
    from skilldsl.commands.optimize import _print_run, trial_share_note
    assert "cancel little" in trial_share_note({"trial_share": 0.02})
    assert "cancel most" in trial_share_note({"trial_share": 0.61})
    assert "cancel part" in trial_share_note({"trial_share": 0.3})
    res = optimize(NoisyQuadratic(n=3, noise=50.0), NoisyQuadratic(n=3).space(), out=tmp_path / "r",
                   common_seeds=True, **KW)
    capsys.readouterr()
    _print_run(res.summary, tmp_path / "r", "")
    assert f"common trials: the trial's share of a run's variance {res.summary['trial_share']:.2f}" in capsys.readouterr().out
