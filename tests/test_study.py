"""The study preset's plan and report, and the Claims section's rules."""

import numpy as np
import pandas as pd
import pytest

from algos.analysis import claims, study
from algos.core import study_plan
from algos.core.config import load_preset, run_config
from algos.core.errors import ConfigError


@pytest.fixture()
def preset(tmp_path, monkeypatch):
    monkeypatch.setattr(study_plan, "ROOT", tmp_path / "results" / "study")
    return load_preset("study")


def _write_log(run, prr_values, every=5000):
    run.out.mkdir(parents=True, exist_ok=True)
    n = len(prr_values)
    pd.DataFrame({"interactions": np.arange(n) * every, "prr": prr_values, "cpu_time_s": np.arange(n) * 1.0,
                  "reward_loss": 0.5, "screening_loss": 0.4, "v_mean": 0.7}).to_csv(run.out / "log.csv", index=False)


def test_area_under_prr_is_the_mean_of_the_curve():
    log = pd.DataFrame({"interactions": [0, 10, 30], "prr": [0.0, 1.0, 1.0]})
    assert study_plan.area_under_prr(log) == pytest.approx((5 + 20) / 30)


def test_variant_changes_resolve_into_the_run_config(preset):
    s = preset["study"]
    assert study_plan.variant_changes(s, "paper") == []
    changes = study_plan.variant_changes(s, "obsnorm__wide")
    assert "dpig.obs_norm=expert" in changes and "dpig.max_interactions=200000" in changes
    cfg = run_config("study", "ours", "hopper", 4, 0, changes)
    assert cfg["dpig"]["reward_hidden"] == [1000, 1000] and cfg["dpig"]["obs_norm"] == "expert"
    assert "--set 'dpig.reward_hidden=[1000, 1000]'" in study_plan.set_flags(s, "paper__wide")
    with pytest.raises(ConfigError, match="'nosuch' is not in the preset's study.variants"):
        study_plan.variant_changes(s, "nosuch")
    with pytest.raises(ConfigError, match="no phase2 entry 'huge'"):
        study_plan.variant_changes(s, "paper__huge")


def test_batch_jobs_name_only_the_missing_seeds_of_a_variant(preset):
    """A variant's Ours-family seeds are one job; once some are finished, the job names only the
    others (Snakemake deletes a job's outputs before it runs); BC is never batched."""
    runs = study_plan.phase1_runs(preset)
    jobs = study_plan.batches(runs)
    assert all(len({(r.task, r.ds, r.algo, r.variant) for r in job}) == 1 for job in jobs)
    assert all(r.algo != "bc" for job in jobs for r in job)
    assert sorted((r.task, r.variant, r.seed) for job in jobs for r in job) == sorted(
        (r.task, r.variant, r.seed) for r in runs if r.algo != "bc")
    paper = [r for r in runs if r.task == "hopper" and r.variant == "paper"]
    _write_log(paper[0], [0.1, 0.2])
    job = next(j for j in study_plan.batches(runs) if j[0].task == "hopper" and j[0].variant == "paper")
    assert [r.seed for r in job] == [1, 2]
    for run in paper[1:]:
        _write_log(run, [0.1, 0.2])
    job = next(j for j in study_plan.batches(runs) if j[0].task == "hopper" and j[0].variant == "paper")
    assert [r.seed for r in job] == [0, 1, 2]  # all finished: the job that made them


def test_a_variant_reads_the_demos_its_changes_ask_for(preset):
    assert study_plan.demos_path(preset, "hopper", "paper") == "experts/hopper/demos.npz"
    assert study_plan.demos_path(preset, "hopper", "tf2017__long") == "experts/hopper/demos_stochastic.npz"


def test_phase2_waits_for_phase1_then_takes_the_best_candidates(preset):
    first = study_plan.planned_runs(preset)
    p1 = preset["study"]["phase1"]
    assert {r.phase for r in first} == {"1", "1b", "bc", "precision"}
    assert len([r for r in first if r.phase == "1"]) == len(p1["variants"]) * len(preset["seeds"])
    pr = preset["study"]["precision"]  # the bfloat16 variant beside its float32 base, which phase 1 and 1b run
    assert {(r.task, r.variant) for r in first if r.phase == "precision"} == {(t, pr["variant"]) for t in pr["tasks"]}
    assert study_plan.ranking(preset) is None
    # phase 1 finished: obsnorm_gp (beyond the paper) scores highest, then rmsprop_tf, then obsnorm
    score = {"obsnorm_gp": 0.6, "rmsprop_tf": 0.5, "obsnorm": 0.4}
    for run in first:
        if run.phase == "1":
            _write_log(run, [0.0, score.get(run.variant, 0.1), score.get(run.variant, 0.1)])
    ranked = study_plan.ranking(preset)
    assert [v for v, _ in ranked[:3]] == ["obsnorm_gp", "rmsprop_tf", "obsnorm"]
    later = [r for r in study_plan.planned_runs(preset) if r.phase not in {"1", "1b", "bc", "precision"}]
    ablations = {(r.algo, r.variant) for r in later if r.phase == "ablation"}
    assert ablations == {("ours_nossf", "rmsprop_tf"), ("ours_int", "rmsprop_tf")}  # best *candidate*
    long = {r.variant for r in later if r.phase == "2 long"}
    assert long == {"rmsprop_tf__long", "obsnorm__long", "obsnorm_gp__long"}  # (7) is better: added
    assert {r.variant for r in later if r.phase == "2 wide"} == {"rmsprop_tf__wide"}


def test_study_report_lists_every_variant_and_what_is_left(preset, tmp_path):
    runs = [r for r in study_plan.planned_runs(preset) if r.phase == "1" and r.variant in ("paper", "obsnorm")]
    for run in runs:
        _write_log(run, [0.0, 0.3, 0.6] if run.variant == "obsnorm" else [0.0, 0.1, 0.2])
    table = study.summary(preset)
    row = table.set_index("variant").loc["obsnorm"]
    assert row["n"] == 3 and row["final PRR"] == pytest.approx(0.6) and row["to PRR 0.5"] == 10000
    assert row["reached 0.9"] == 0 and row["AUC"] == pytest.approx(0.3)
    text = study.markdown(preset, table)
    assert "Not yet: phase 1 has unfinished runs" in text
    assert "ours-rmsprop_tf/seed0` (phase 1)" in text and "ours-obsnorm/seed0` (phase 1)" not in text


def test_an_unfinished_runs_partial_log_is_reported_as_partial_until_its_log_csv(preset):
    first = study_plan.planned_runs(preset)
    for run in first:
        if run.phase == "1":
            _write_log(run, [0.0, 0.2, 0.3])
    wide = [r for r in study_plan.planned_runs(preset) if r.phase == "2 wide"]
    assert len(wide) == 3
    for run in wide:  # stopped at 10k of the phase's 200k: evaluations so far and the run's config
        _write_log(run, [0.0, 0.5, 0.95])
        (run.out / "log.csv").rename(run.out / study.PARTIAL_LOG)
        (run.out / "config.yaml").write_text("dpig:\n  max_interactions: 200000\n")
    _write_log(wide[0], [0.0, 0.5, 0.95, 0.97])  # one finished: its log.csv supersedes the partial log
    table = study.summary(preset)
    row = table[table.phase == "2 wide"].iloc[0]
    assert (row["n"], row["finished"], row["interactions"]) == (3, 1, 15000)
    assert row["final PRR"] == pytest.approx((0.97 + 0.95 + 0.95) / 3)
    text = study.markdown(preset, table)
    assert f"{wide[1].out}` (phase 2 wide): partial, evaluated to 10,000 of 200,000 interactions" in text
    assert f"{wide[0].out}` (phase 2 wide)" not in text
    assert study_plan.ranking(preset) is not None  # a partial log never counts as a finished run
    table.to_csv(study_plan.ROOT / "study.csv", index=False)
    lines = claims.study_lines(study_plan.ROOT / "study.csv")
    assert any(f"`{row['variant']}` (3 seeds, 2 of them partial, so far" in line for line in lines)


def _tables(final_rows, inter_rows=(), t1_rows=(), seeds=3):
    """final.csv, interactions.csv and table1.csv as the claims read them, every row from ``seeds`` seeds."""
    final = pd.DataFrame(final_rows, columns=["task", "ds", "algo", "final_prr"]).assign(n=seeds)
    inter = pd.DataFrame(inter_rows, columns=["task", "ds", "algo", "to_0.9"]).assign(n=seeds)
    t1 = pd.DataFrame(t1_rows, columns=["task", "ds", "ratio", "paper_ratio", "criterion_gail", "criterion_ours"])
    return final, inter, t1.assign(n_gail=seeds, n_ours=seeds)


def test_a_finding_on_fewer_seeds_than_the_preset_runs_says_so():
    laptop = load_preset("laptop")  # 3 seeds
    final, inter, t1 = _tables([("reacher", 4, "ours", 0.95)], [("reacher", 4, "ours", 6000.0),
                                                              ("reacher", 4, "gail", 30000.0)])
    runs = pd.DataFrame(columns=["task", "ds", "algo", "interactions", "prr"])
    _, (c2,) = claims.claim_c2(laptop, final, inter, t1, runs)
    assert "seeds so far" not in c2.text
    inter.loc[inter.algo == "gail", "n"] = 1
    _, (c2,) = claims.claim_c2(laptop, final, inter, t1, runs)
    assert "GAIL / Ours = 5.0 (seeds so far: GAIL 1 of 3): does not hold" in c2.text


def test_claims_rules_separate_holds_fails_and_untestable():
    laptop = load_preset("laptop")  # Ours: Reacher 20k of the paper's 100k, Hopper 30k of 2M
    final, inter, t1 = _tables(
        [("reacher", 4, "ours", 0.95), ("reacher", 4, "ours_nossf", 0.80), ("reacher", 4, "bc", 0.97),
         ("hopper", 4, "ours", 0.20), ("hopper", 4, "ours_nossf", 0.18), ("hopper", 4, "bc", 0.70)],
        [("reacher", 4, "ours", 6000.0), ("reacher", 4, "gail", 30000.0),
         ("hopper", 4, "ours", float("inf")), ("hopper", 4, "gail", float("inf"))],
        [("reacher", 4, 3.0, 28.95, "a", "a"), ("hopper", 4, 2.0, 4.29, "b", "b")])
    runs = pd.DataFrame(columns=["task", "ds", "algo", "interactions", "prr"])
    verdict, lines = claims.claim_c1(laptop, final, inter, t1, runs)
    assert verdict == claims.UNTESTABLE and lines[0].text.endswith(claims.HOLDS) and lines[1].text.endswith(claims.UNTESTABLE)
    verdict, lines = claims.claim_c2(laptop, final, inter, t1, runs)
    assert lines[0].text.endswith(claims.FAILS) and "GAIL / Ours = 5.0" in lines[0].text and verdict == claims.FAILS
    verdict, lines = claims.claim_c3(laptop, final, inter, t1, runs)
    assert lines[0].text.endswith(claims.HOLDS) and lines[1].text.endswith(claims.UNTESTABLE)
    verdict, lines = claims.claim_c4(laptop, final, inter, t1, runs)
    assert verdict == claims.UNTESTABLE and lines[0].text.endswith(claims.HOLDS)  # Hopper: neither reached 0.5
    verdict, lines = claims.claim_c5(laptop, final, inter, t1, runs)
    assert lines[0].text.endswith(claims.FAILS)  # BC 0.97 is not below Ours 0.95 on Reacher
    assert lines[1].text.endswith(claims.UNTESTABLE)  # Hopper: Ours short of the expert at 30k of 2M
    assert verdict == claims.FAILS


def test_claims_cite_the_longest_study_runs_first(tmp_path):
    rows = [("1", "paper", 100_000, 0.2), ("1", "tf2017", 100_000, 0.4), ("2 long", "tf2017__long", 500_000, 0.3)]
    pd.DataFrame([{"phase": ph, "task": "hopper", "method": "Ours", "variant": v, "n": 3, "interactions": n,
                   "final PRR": auc, "min": auc, "max": auc, "best PRR": auc, "AUC": auc, "reached 0.9": 0}
                  for ph, v, n, auc in rows]).to_csv(tmp_path / "study.csv", index=False)
    lines = claims.study_lines(tmp_path / "study.csv")
    assert lines[0].startswith("- The study on Hopper") and all(line.startswith("  - ") for line in lines[1:])
    assert [line.split("`")[1] for line in lines[1:]] == ["tf2017__long", "tf2017", "paper"]


def test_claims_decide_c2_and_c3_against_the_paper_settings_gail(tmp_path):
    """The paper's GAIL (one seed) beside the study's variants that reached PRR 0.9: C2 from the
    interactions to 0.9, C3 from the CPU time to PRR 1; a run stopped early gives only a bound.
    With several seeds: the median interactions (a seed stopped early below 0.9 counted at what it
    ran and as never, so a median it decides is a range, decided where the range is) and the mean
    CPU time; a median seed that ran its budget without reaching 0.9 bounds the ratio by the budget."""
    dirs = []
    for seed in range(3):  # Ours: PRR 0.9 at 300k, PRR 1 after 1000 CPU s
        d = tmp_path / "ours-v" / f"seed{seed}"
        d.mkdir(parents=True)
        (d / "config.yaml").write_text("batch: {size: 3}\n")
        pd.DataFrame({"interactions": [0, 300_000, 400_000], "prr": [0.0, 0.95, 1.01],
                      "cpu_time_s": [0.0, 800.0, 1000.0]}).to_csv(d / "log.csv", index=False)
        dirs.append(str(d))
    pd.DataFrame([{"task": "hopper", "ds": 4, "method": "Ours", "variant": "v", "n": 3, "to PRR 0.9": 300_000,
                   "runs": " ".join(dirs)}]).to_csv(tmp_path / "study.csv", index=False)
    run, note = tmp_path / "gail" / "log.csv", tmp_path / "note" / "partial_log.csv"
    note.parent.mkdir()
    (note.parent / "config.yaml").write_text("machines: ['AMD EPYC, AVX2']\n")
    pd.DataFrame({"interactions": [0, 350_000, 700_000], "prr": [0.0, 0.3, 0.5],
                  "cpu_time_s": [0.0, 250.0, 500.0]}).to_csv(note, index=False)
    lines = claims.paper_gail_lines(tmp_path / "study.csv", [run], [note])
    assert "stopped early at 700,000" in lines["C2"][0]
    assert lines["C2"][1].endswith("GAIL 700,000 or more; a seed stopped early below it decides GAIL's median: "
                                   "GAIL / Ours > 2.3: " + claims.UNTESTABLE)
    assert lines["C3"][1].endswith("criteria GAIL b / Ours a; CPUs: GAIL AMD EPYC, AVX2 (1), Ours not recorded (3): "
                                   + claims.UNTESTABLE)
    pd.DataFrame({"interactions": [0, 2_000_000, 3_000_000], "prr": [0.0, 0.92, 1.0],
                  "cpu_time_s": [0.0, 1500.0, 2000.0]}).to_csv(note, index=False)
    lines = claims.paper_gail_lines(tmp_path / "study.csv", [run], [note])  # stopped by the rule: PRR 1
    assert "to PRR 1 or its 25,000,000 interactions, the study's stop rule; seed 0 stopped at its first evaluation " \
        "with PRR >= 1.0, 3,000,000 interactions" in lines["C2"][0]
    assert lines["C2"][1].endswith("GAIL / Ours = 6.7: " + claims.FAILS)
    assert lines["C3"][1].endswith("ratio 2.00 (paper 4.29), criteria GAIL a / Ours a; CPUs: GAIL AMD EPYC, AVX2 "
                                   "(1), Ours not recorded (3): " + claims.HOLDS)
    run.parent.mkdir()
    (run.parent / "config.yaml").write_text("algo: gail\n")
    pd.DataFrame({"interactions": [0, 4_000_000, 6_000_000], "prr": [0.0, 0.92, 1.0],
                  "cpu_time_s": [0.0, 3000.0, 4000.0]}).to_csv(run, index=False)
    lines = claims.paper_gail_lines(tmp_path / "study.csv", [run], [note])  # the finished run wins over the note
    assert "finished at 6,000,000" in lines["C2"][0]
    assert lines["C2"][1].endswith("GAIL / Ours = 13.3: " + claims.HOLDS)
    assert "batch shares (K=3)" in lines["C3"][1] and "ratio 4.00 (paper 4.29)" in lines["C3"][1]
    assert lines["C3"][1].endswith("criteria GAIL a / Ours a; CPUs: GAIL not recorded (1), Ours not recorded (3): "
                                   + claims.HOLDS)
    more = [tmp_path / f"note{seed}" / "partial_log.csv" for seed in (1, 2)]
    for path, prr, cpu in zip(more, ([0.0, 0.5, 0.8], [0.0, 0.95, 1.0]), (6000.0, 2000.0)):
        path.parent.mkdir()
        (path.parent / "config.yaml").write_text("machines: ['AMD EPYC, AVX2']\n")
        pd.DataFrame({"interactions": [0, 2_500_000, 5_000_000], "prr": prr,
                      "cpu_time_s": [0.0, cpu / 2, cpu]}).to_csv(path, index=False)
    runs, notes = [run, tmp_path / "none1", tmp_path / "none2"], [note, *more]
    lines = claims.paper_gail_lines(tmp_path / "study.csv", runs, notes)  # 4M, not yet in 5M, 2.5M
    assert ("3 seeds, the median of their interactions and the mean of their CPU times: seed 0 finished"
            in lines["C2"][0])
    assert "seed 1 stopped early at 5,000,000" in lines["C2"][0] and "seed 2 stopped at its first" in lines["C2"][0]
    assert lines["C2"][1].endswith("GAIL 4,000,000; GAIL / Ours = 13.3: " + claims.HOLDS)
    assert lines["C3"][1].endswith("criteria GAIL ab / Ours a; CPUs: GAIL AMD EPYC, AVX2 (2); not recorded (1), Ours "
                                   "not recorded (3): " + claims.UNTESTABLE)  # seed 1 never reached PRR 1
    pd.DataFrame({"interactions": [0, 1_000_000], "prr": [0.0, 0.5], "cpu_time_s": [0.0, 900.0]}).to_csv(
        more[1], index=False)
    lines = claims.paper_gail_lines(tmp_path / "study.csv", runs, notes)  # 4M, not yet in 5M, not yet in 1M
    assert lines["C2"][1].endswith("GAIL 4,000,000 or more; a seed stopped early below it decides GAIL's median: "
                                   "GAIL / Ours > 13.3: " + claims.HOLDS)
    pd.DataFrame({"interactions": [0, 2_000_000, 2_500_000], "prr": [0.0, 0.95, 1.0], "cpu_time_s": [0.0, 1.0, 2.0]}
                 ).to_csv(more[0], index=False)
    pd.DataFrame({"interactions": [0, 2_000_000, 3_000_000], "prr": [0.0, 0.92, 1.0], "cpu_time_s": [0.0, 1.0, 2.0]}
                 ).to_csv(run, index=False)
    lines = claims.paper_gail_lines(tmp_path / "study.csv", runs, notes)  # 2M, 2M, not yet in 1M: 2M to 2M
    assert lines["C2"][1].endswith("GAIL 2,000,000; GAIL / Ours = 6.7: " + claims.FAILS)
    pd.DataFrame({"interactions": [0, 2_500_000], "prr": [0.0, 0.95], "cpu_time_s": [0.0, 1.0]}).to_csv(
        more[0], index=False)
    lines = claims.paper_gail_lines(tmp_path / "study.csv", runs, notes)  # 2M, 2.5M, not yet in 1M
    assert lines["C2"][1].endswith("GAIL 2,000,000 to 2,500,000; a seed stopped early below it decides GAIL's "
                                   "median: GAIL / Ours = 6.7 to 8.3: " + claims.FAILS)
    pd.DataFrame({"interactions": [0, 3_000_000], "prr": [0.0, 0.5], "cpu_time_s": [0.0, 1.0]}).to_csv(
        run, index=False)
    lines = claims.paper_gail_lines(tmp_path / "study.csv", runs, notes)  # never in 3M, 2.5M, not yet in 1M
    assert lines["C2"][1].endswith("GAIL 2,500,000 or more; a seed stopped early below it decides GAIL's median: "
                                   "GAIL / Ours > 8.3: " + claims.UNTESTABLE)
    lines = claims.paper_gail_lines(tmp_path / "study.csv", [run], [note])  # finished without reaching it
    assert lines["C2"][1].endswith("GAIL never; GAIL's median seed never reached it in 25,000,000: ratio > 83.3: "
                                   + claims.HOLDS)


def _runs(rows):
    """``load_runs``' frame from (task, algo, seed, interactions, episodes, prr) rows, ds 4."""
    frame = pd.DataFrame(rows, columns=["task", "algo", "seed", "interactions", "episodes", "prr"])
    return frame.assign(ds=4)


def test_the_verdict_table_gives_each_cells_verdict_and_budget():
    """One row per cell in the preset's task order, the episodes Ours' runs completed of the paper's M
    with the interactions that took, and each claim's verdict there; C5's two findings in one cell
    combine (one fails: does not hold)."""
    six = load_preset("six_tasks")
    findings = {"C1": [claims.Finding("hopper", 4, claims.HOLDS, ""), claims.Finding("reacher", 4, claims.UNTESTABLE, "")],
                "C5": [claims.Finding("hopper", 4, claims.HOLDS, ""), claims.Finding("hopper", 4, claims.FAILS, "")],
                "C6": []}
    runs = _runs([("reacher", "ours", s, n, n // 50, 0.5) for s in range(3) for n in (0, 20_000)]
                 + [("hopper", "ours", s, n, e, 0.9) for s, end, m in ((0, 812_345, 2000), (1, 1_020_000, 2001))
                    for n, e in ((0, 0), (end, m))])
    rows = [line for line in claims.verdict_table(six, findings, runs) if line.startswith("| ") and "task" not in line]
    assert rows == ["| reacher | 4 | 400 of 2,000 (20,000) | not testable | - | - |",
                    "| hopper | 4 | 2,000-2,001 of 2,000 (812,345-1,020,000) | holds | does not hold | - |"]


def test_a_cell_is_judged_at_the_papers_budget_in_episodes_and_compared_where_both_ran():
    r"""Ours below PRR 0.9 after the paper's M episodes does not hold C1 (not 'not testable'), however
    few interactions that took; before M at its cap it is not testable. Against a shorter Ours\SSF,
    C4 compares both at the shorter runs' last evaluation, and says so; against one that completed M
    episodes in fewer interactions, both are at the paper's budget and compared at their ends."""
    six = load_preset("six_tasks")
    final, inter, t1 = _tables([("walker2d", 4, "ours", 0.80), ("walker2d", 4, "ours_nossf", 0.55)])
    done = [("walker2d", "ours", s, n, e, p) for s in range(3)
            for n, e, p in ((0, 0, 0.0), (300_000, 1500, 0.65), (700_000, 2000, 0.80))]
    short = [("walker2d", "ours_nossf", s, n, e, p) for s in range(3) for n, e, p in ((0, 0, 0.0), (300_000, 1400, 0.55))]
    verdict, (c1,) = claims.claim_c1(six, final, inter, t1, _runs(done + short))
    assert verdict == claims.FAILS and "after 2,000 of 2,000 episodes (700,000 interactions)" in c1.text
    capped = [row for row in done if row[3] <= 300_000]
    verdict, _ = claims.claim_c1(six, final, inter, t1, _runs(capped + short))
    assert verdict == claims.UNTESTABLE
    verdict, (c4,) = claims.claim_c4(six, final, inter, t1, _runs(done + short))
    assert "Ours 0.65, Ours\\SSF 0.55 at 300,000 interactions (the shorter runs' last evaluation)" in c4.text
    assert verdict == claims.HOLDS  # ahead by more than the margin where both ran
    at_m = [("walker2d", "ours_nossf", s, n, e, p) for s in range(3)
            for n, e, p in ((0, 0, 0.0), (300_000, 2000, 0.55))]  # M episodes before 300k: the paper's budget too
    verdict, (c4,) = claims.claim_c4(six, final, inter, t1, _runs(done + at_m))
    assert "Ours 0.80, Ours\\SSF 0.55 (each after the paper's M episodes)" in c4.text
    assert verdict == claims.HOLDS


def test_claims_report_the_averaged_policy_beside_ours():
    laptop = load_preset("laptop")
    final, inter, t1 = _tables([("hopper", 4, "ours", 0.5), ("hopper", 4, "ours_avg", 0.93)],
                               [("hopper", 4, "ours", 40000.0), ("hopper", 4, "ours_avg", 60000.0),
                                ("hopper", 4, "gail", float("inf"))])
    runs = pd.DataFrame(columns=["task", "ds", "algo", "interactions", "prr"])
    _, (c1,) = claims.claim_c1(laptop, final, inter, t1, runs)
    assert "final PRR 0.50; its averaged policy (beyond the paper) 0.93" in c1.text
    _, (c2,) = claims.claim_c2(laptop, final, inter, t1, runs)
    assert "Ours 40,000 (its averaged policy, beyond the paper: 60,000)" in c2.text


def test_the_precision_check_compares_each_precision_with_the_others_seed_range(preset):
    from algos.analysis import precision

    p = preset["study"]["precision"]
    curves = {p["base"]: [[0.0, 0.5, 0.9], [0.0, 0.6, 1.0], [0.0, 0.4, 0.8]],  # final 0.8..1.0, mean 0.9
              p["variant"]: [[0.0, 0.5, 0.85], [0.0, 0.5, 0.95], [0.0, 0.6, 0.9]]}
    for variant, prrs in curves.items():
        for seed, values in enumerate(prrs):
            _write_log(study_plan.StudyRun("1", "hopper", 4, "ours", variant, seed), values)
    runs = precision.compared_runs(preset)
    frame = precision.table(runs)
    assert len(frame) == 6 and set(frame.precision) == {"float32", "bfloat16"}
    assert precision.within_spread(frame)
    assert frame[frame.precision == "float32"]["to 0.9"].tolist() == [10000.0, 10000.0, float("inf")]
    text = precision.markdown(preset, runs, frame)
    assert "| hopper | bfloat16 | 3 | 0.90 [0.85, 0.95] |" in text and "hopper: the difference is within" in text
    assert "| halfcheetah | bfloat16 | 0 | not run yet |" in text
    shifted = frame.assign(final=np.where(frame.precision == "bfloat16", frame.final - 0.5, frame.final))
    assert not precision.within_spread(shifted)
