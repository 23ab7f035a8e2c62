"""Reports: Table 1 for reading, and figures that the same runs render to the same bytes."""

import time
from pathlib import Path

import pandas as pd
import yaml

from algos.analysis.figures import curve_figure
from algos.analysis.reports import table1_markdown
from algos.core.config import load_preset, stopped_cells


def test_table1_markdown_rounds_and_names_each_cells_criterion():
    frame = pd.DataFrame([{"task": "hopper", "ds": 4, "ratio": 2.0598432808946354, "paper_ratio": 4.29,
                           "cpu_s_gail": 356.54033, "cpu_s_ours": 173.091, "criterion_gail": "a",
                           "criterion_ours": "ab", "prr_gail": 1.0249, "prr_ours": 0.25400697, "n_gail": 3,
                           "n_ours": 2, "cpus_gail": "not recorded (3)", "cpus_ours": "AMD EPYC, AVX2 (2)",
                           "runs": "results/x results/y"}])
    text = table1_markdown(frame, "laptop")
    row = next(line for line in text.splitlines() if line.startswith("| Hopper-v5"))
    assert row == ("| Hopper-v5 | 4 | 4.29 | 2.06 | a (reached PRR 1) | a and b (seeds differ) | 1.02 | 0.25 | "
                   "356.5 | 173.1 | 3 / 2 | not recorded (3) / AMD EPYC, AVX2 (2) |")
    assert "results/x" not in text  # the run lists stay in the CSV


def test_the_cpus_of_a_cells_runs_are_counted_by_kind(tmp_path):
    from algos.analysis.metrics import cpu_kinds

    machines = [["AMD EPYC, AVX2"], ["AMD EPYC, AVX2"], None, ["AMD EPYC, AVX-512", "AMD EPYC, AVX2"]]
    dirs = []
    for i, kinds in enumerate(machines):
        (tmp_path / str(i)).mkdir()
        (tmp_path / str(i) / "config.yaml").write_text(yaml.safe_dump({"algo": "ours", **({"machines": kinds} if kinds else {})}))
        dirs.append(str(tmp_path / str(i)))
    assert cpu_kinds(dirs) == "AMD EPYC, AVX-512 then AMD EPYC, AVX2 (1); AMD EPYC, AVX2 (2); not recorded (1)"


def test_table1_markdown_says_when_no_cell_has_runs():
    assert "no cell has finished runs" in table1_markdown(pd.DataFrame(columns=["task"]), "smoke")


def test_the_same_runs_render_the_same_bytes(tmp_path):
    curve_figure("laptop", tmp_path / "a", ["ours", "mgail"], tasks=["hopper"])
    time.sleep(1.1)  # a creation date in the files would now differ
    curve_figure("laptop", tmp_path / "b", ["ours", "mgail"], tasks=["hopper"])
    for ext in ("png", "pdf"):
        first, second = (tmp_path / f"a.{ext}").read_bytes(), (tmp_path / f"b.{ext}").read_bytes()
        assert first == second, ext
        assert b"CreationDate" not in first


def test_a_panel_tells_whether_any_method_drew_a_curve_against_interactions():
    """BC alone (no interactions) draws only a level line: the panel says so, and Figure 1 then gives it
    the online panels' interactions axis and a note instead of a log axis around 1."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from algos.analysis.figures import curve_panel

    bc = pd.DataFrame({"algo": "bc", "seed": [0, 1], "interactions": 0, "prr": [0.8, 0.9]})
    ours = pd.DataFrame({"algo": "ours", "seed": 0, "interactions": [0, 5000, 10000], "prr": [0.0, 0.3, 0.6]})
    fig, (a, b) = plt.subplots(1, 2)
    assert not curve_panel(a, bc, ["ours", "bc"]) and curve_panel(b, pd.concat([bc, ours]), ["ours", "bc"])
    plt.close(fig)


def _fake_run(root, preset, task, ds, algo, seed, prr, every):
    out = root / "results" / preset / task / f"ds{ds}" / algo / f"seed{seed}"
    out.mkdir(parents=True)
    pd.DataFrame({"interactions": [i * every for i in range(len(prr))], "prr": prr,
                  "cpu_time_s": [float(i) for i in range(len(prr))]}).to_csv(out / "log.csv", index=False)


def test_comparison_puts_dac_beside_the_other_presets_methods(tmp_path, monkeypatch):
    """The dac preset's `compare_with` (laptop: ours, gail, bc): DAC's runs and laptop's GAIL in one
    table, GAIL's interactions to PRR 0.9 over DAC's (a lower bound from GAIL's budget where GAIL
    never reached it), and laptop's methods not listed left out."""
    from algos.analysis.reports import comparison_report

    monkeypatch.chdir(tmp_path)
    for seed in (0, 1):
        _fake_run(tmp_path, "dac", "reacher", 4, "dac", seed, [0.0, 0.5, 0.95, 0.97], every=10_000)  # 0.9 at 20k
        _fake_run(tmp_path, "laptop", "reacher", 4, "gail", seed, [0.0, 0.5, 0.91], every=100_000)  # at 200k
        _fake_run(tmp_path, "laptop", "reacher", 4, "mgail", seed, [0.0, 1.0], every=1000)  # not compared
        _fake_run(tmp_path, "dac", "reacher", 25, "dac", seed, [0.0, 0.95], every=20_000)  # 0.9 at 20k
        _fake_run(tmp_path, "laptop", "reacher", 25, "gail", seed, [0.0, 0.5, 0.6], every=150_000)  # never
    comparison_report("dac", tmp_path / "cmp")
    text = (tmp_path / "cmp.md").read_text()
    assert (tmp_path / "cmp.png").is_file() and (tmp_path / "cmp.pdf").is_file()
    final = text.split("## Final PRR")[1].split("##")[0]
    assert "| reacher | 4 | gail | GAIL | laptop | 2 | 0.91 |" in final
    assert "| reacher | 4 | dac | DAC (beyond the paper) | dac | 2 | 0.97 |" in final
    assert "mgail" not in text and "hopper" not in text
    reach = text.split("## Interactions to PRR 0.9 and 1.0")[1].split("##")[0].splitlines()
    header = next(line for line in reach if line.startswith("| task"))
    dac = next(line for line in reach if "| dac |" in line)
    assert float(dict(zip(header.strip("|").split(" | "), dac.strip("|").split(" | ")))["to_0.9"]) == 20_000
    ratios = text.split("## GAIL's interactions over each method's")[1].splitlines()
    assert "| reacher | 4 | DAC (beyond the paper) | 0.9 | 2e+04 | 2e+05 | 2 | 2e+05 | 10 |" in ratios
    assert "| reacher | 25 | DAC (beyond the paper) | 0.9 | 2e+04 | inf | 0 | 3e+05 | > 15 |" in ratios
    assert "| reacher | 25 | DAC (beyond the paper) | 1 | inf | inf | 0 | 3e+05 | - |" in ratios


def _log_run(root, task, algo, seed, prr, prr_avg=None, every=5000, preset="six_tasks", name="log.csv",
             overrides=(), episode_length=50):
    """A run's log (``name``) of PRR values ``prr`` every ``every`` interactions, and its config.yaml
    (the preset's settings with ``overrides``)."""
    from algos.core.config import run_config

    ds = load_preset(preset)["ds"][task][0]  # the preset's first dataset size of the task
    out = root / "results" / preset / task / f"ds{ds}" / algo / f"seed{seed}"
    out.mkdir(parents=True, exist_ok=True)
    config = run_config(preset, algo, task, ds, seed, overrides)
    (out / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    log = {"interactions": [i * every for i in range(len(prr))],
           "episodes": [i * every // episode_length for i in range(len(prr))], "prr": prr, "return_mean": prr,
           "cpu_time_s": [float(i) for i in range(len(prr))]}
    if prr_avg is not None:
        log.update(prr_avg=prr_avg, return_mean_avg=prr_avg)
    pd.DataFrame(log).to_csv(out / name, index=False)


def test_an_averaged_policy_is_tabulated_as_a_method_of_its_own(tmp_path, monkeypatch):
    """Ours' averaged policy (prr_avg) gets its own labelled rows right after Ours' in the final and
    interactions tables; a method without one (BC) gets none."""
    from algos.analysis.reports import final_table, interactions_table

    monkeypatch.chdir(tmp_path)
    for seed in (0, 1, 2):
        _log_run(tmp_path, "hopper", "ours", seed, [0.0, 0.95, 0.4], prr_avg=[0.0, 0.5, 0.92])
        _log_run(tmp_path, "hopper", "bc", seed, [0.6], every=0)
    final = final_table("six_tasks")
    assert final.algo.tolist() == ["ours", "ours_avg", "bc"]
    assert final.set_index("algo").final_prr.round(2).to_dict() == {"ours": 0.4, "ours_avg": 0.92, "bc": 0.6}
    assert final.method.tolist() == ["Ours", "Ours, averaged policy (beyond the paper)", "BC"]
    reach = interactions_table("six_tasks").set_index("algo")
    assert reach.loc["ours", "to_0.9"] == 5000 and reach.loc["ours_avg", "to_0.9"] == 10_000


def test_run_status_lists_finished_partial_and_missing_runs(tmp_path, monkeypatch):
    from algos.analysis.reports import run_status, run_status_markdown

    monkeypatch.chdir(tmp_path)
    _log_run(tmp_path, "reacher", "ours", 0, [0.0, 0.9], overrides=["dpig.max_interactions=20000"])
    _log_run(tmp_path, "reacher", "ours", 1, [0.0, 0.5, 0.7], name="partial_log.csv")
    _log_run(tmp_path, "reacher", "ours_int", 0, [0.0, 0.9])
    # a run capped below the preset's budget now, which completed its M episodes first, is at that budget
    _log_run(tmp_path, "hopper", "ours", 0, [0.0, 0.5, 0.9], every=100_000, episode_length=100,
             overrides=["dpig.max_interactions=300000"])
    # the run at the preset's budget that will replace reacher's seed 0, its evaluations so far
    longer = tmp_path / "results" / "notes" / "budget" / "six_tasks" / "reacher" / "ds4" / "ours" / "seed0"
    longer.mkdir(parents=True)
    pd.DataFrame({"interactions": [0, 40_000, 80_000], "episodes": [0, 800, 1600], "prr": [0.0, 0.3, 0.456],
                  "cpu_time_s": [0.0, 7200.0, 14_400.0]}).to_csv(longer / "partial_log.csv", index=False)
    # an older-budget run whose replacement has not started: 600 of 2,000 episodes at its 300,000
    # interactions, 500 interactions per episode over its last 100,000
    _log_run(tmp_path, "walker2d", "ours", 0, [0.0, 0.1, 0.2, 0.3], every=100_000, episode_length=500,
             overrides=["dpig.max_interactions=300000"])
    # the same, on Ant, whose replacement is only 5,000 interactions in: too few to read a rate from
    _log_run(tmp_path, "ant", "ours", 0, [0.0, 0.1, 0.2, 0.3], every=100_000, episode_length=500,
             overrides=["dpig.max_interactions=300000"])
    started = tmp_path / "results" / "notes" / "budget" / "six_tasks" / "ant" / "ds4" / "ours" / "seed0"
    started.mkdir(parents=True)
    pd.DataFrame({"interactions": [0, 5000], "episodes": [0, 500], "prr": [0.0, 0.0],
                  "cpu_time_s": [0.0, 99.0]}).to_csv(started / "partial_log.csv", index=False)
    (longer / "earlier").mkdir()  # a run of it before, whose checkpoint was lost (tools/collect_long_runs.py)
    pd.DataFrame({"interactions": [0, 60_000], "episodes": [0, 1200], "prr": [0.0, 0.61]}).to_csv(
        longer / "earlier" / "partial_log.csv", index=False)
    status = run_status("six_tasks").set_index(["task", "method"])
    assert status.loc[("hopper", "Ours"), "older budget"] == "-"
    assert status.loc[("reacher", "Ours")].to_dict() == {
        "ds": 4, "finished": 1, "partial": "seed 1 to 10,000", "to run": "seed 2",
        "older budget": "seed 0 at 20,000 interactions",
        "at the preset's budget, so far": (
            "seed 0: 1,600 of 2,000 episodes (80,000 interactions), PRR 0.46 at its last evaluation, trained again "
            "from the start after an earlier run lost its checkpoint at 1,200 of 2,000 episodes (60,000 "
            "interactions), PRR 0.61 at its last evaluation (earlier/partial_log.csv)"),
        # 400 episodes left at 50 interactions and 0.18 CPU s per interaction
        "left": "about 20,000 interactions, 1.0 CPU hours", "stopped": "-"}
    # from the older run, its replacement not 50,000 interactions in: 1,400 episodes left at 500
    # interactions each, after the older run's 300,000 (capped at 2,000,000)
    assert status.loc[("walker2d", "Ours"), "left"] == "about 1,000,000 interactions, 0.0 CPU hours"
    assert status.loc[("ant", "Ours"), "left"] == "about 1,000,000 interactions, 0.0 CPU hours"
    assert status.loc[("reacher", "Ours\\int"), "left"] == "-"
    assert status.loc[("reacher", "Ours\\int"), "older budget"] == "-"  # trained to the preset's budget
    assert "MGAIL" not in status.loc["reacher"].index and "MGAIL" in status.loc["hopper"].index
    assert status.loc[("humanoid", "BC (stochastic demos)"), "to run"] == "seed 0, seed 1, seed 2"
    why = stopped_cells(load_preset("six_tasks"))[("humanoid", 80, "dac")]
    assert status.loc[("humanoid", "DAC (beyond the paper)"), "stopped"] == why
    text = run_status_markdown("six_tasks")
    assert text.startswith("5 runs are finished")
    older, text = text.split("Still to finish")
    assert "| reacher | 4 | Ours | seed 0 at 20,000 interactions | seed 0: 1,600 of 2,000" in older
    assert "seed 0: not started | about 1,000,000 interactions, 0.0 CPU hours |" in older
    assert "Ours\\int" not in older
    todo, stopped = text.split("Stopped before their budget")
    assert "| reacher | 4 | Ours | 1 | seed 1 to 10,000 | seed 2 |" in todo and "| humanoid | 80 | DAC" not in todo
    assert stopped.count("| humanoid |") == 1 and why in stopped and "| reacher |" not in stopped


def test_the_committed_results_page_is_what_the_committed_reports_render():
    """docs/results.md is generated (`python -m algos report results`): rendered again from the
    committed reports and runs, it is the committed file byte for byte, so no number in it is typed
    by hand or left behind by a later run."""
    from algos.analysis.results_page import render

    assert render() == Path("docs/results.md").read_text()


def test_the_results_page_counts_the_seeds_that_reached_a_level_even_when_the_median_did_not():
    """The median counts a seed that never reached the level as never: one seed of three at 215k
    leaves the median at never, and the cell must still say that one seed got there."""
    from algos.analysis.results_page import reach_table

    inter = pd.DataFrame({"task": ["hopper"] * 2, "ds": [4, 4], "method": ["Ours", "Ours\\SSF"],
                          "n": [3, 3], "to_0_9": [215000.0, float("inf")], "reached_0_9": [2, 1]})
    row = reach_table(inter)[-1]
    assert row == "| hopper | 4 | 215,000 (2/3) | not reached (1/3) |"


def test_the_cpu_table_is_each_finished_runs_last_cpu_time_per_interaction(tmp_path, monkeypatch):
    """Training CPU per run: the last cpu_time_s of each finished log (a partial one is not counted),
    its batch size from config.yaml, and CPU ms per interaction; an offline method has none."""
    import yaml

    from algos.analysis.results_page import cpu_table

    monkeypatch.chdir(tmp_path)
    for seed, prr in ((0, [0.0, 0.5, 0.9]), (1, [0.0, 0.5, 0.9, 1.0, 1.0])):
        _log_run(tmp_path, "hopper", "ours", seed, prr)
    _log_run(tmp_path, "hopper", "ours", 2, [0.0] * 9, name="partial_log.csv")
    _log_run(tmp_path, "hopper", "bc", 0, [0.5], every=0)
    for algo, seed, size in (("ours", 0, 3), ("ours", 1, 3), ("ours", 2, 3), ("bc", 0, 1)):
        config = tmp_path / "results/six_tasks/hopper/ds4" / algo / f"seed{seed}" / "config.yaml"
        config.write_text(yaml.safe_dump({"algo": algo, **({"batch": {"size": size}} if size > 1 else {})}))
    lines = cpu_table("six_tasks")
    # seed 0: 2 s for 10k interactions, seed 1: 4 s for 20k: 0.2 ms per interaction each
    assert lines[2:] == ["| hopper | 4 | Ours | 2 | 3 | 20,000 | 3 (2 to 4) | 0.20 |",
                         "| hopper | 4 | BC | 1 | 1 | 0 | 0 (0 to 0) | - (offline) |"]


def test_the_readmes_claims_block_is_the_default_presets_verdicts():
    """The README's Claims block is generated (`python -m algos report readme`) from the default
    preset's committed tables and runs, and its rows per cell are those of that preset's paper_tables.md."""
    from algos.analysis.readme import README_CLAIMS, readme_claims
    from algos.core.config import default_preset, report_paths

    start, end = README_CLAIMS
    block = Path("README.md").read_text().split(start, 1)[1].split(end, 1)[0]
    assert block == "\n" + readme_claims(default_preset()), "run `python -m algos report readme`"
    cells = [line for line in block.splitlines() if line.startswith("| ") and not line.startswith("| all cells")]
    assert cells and all(line in Path(report_paths(default_preset())[0]).read_text() for line in cells)


def test_the_runs_and_cpu_hours_the_docs_state_are_the_committed_logs():
    """README (the default grid) and docs/presets.md (each preset's entry) state a grid's size and
    training cost ("126 runs, 45.2 CPU hours"): its finished runs' count and the sum of their last
    cpu_time_s (``training_cpu``, as docs/results.md tabulates them), to a tenth of an hour."""
    import re

    from algos.analysis.results_page import training_cpu
    from algos.core.config import default_preset

    def measured(preset: str) -> tuple[int, str]:
        runs = training_cpu(preset)
        return len(runs), f"{runs.cpu_s.sum() / 3600:.1f}"

    def stated(text: str) -> tuple[int, str] | None:
        found = re.search(r"(\d+) runs, (\d+\.\d) CPU hours", " ".join(text.split()))
        return (int(found[1]), found[2]) if found else None

    assert stated(Path("README.md").read_text()) == measured(default_preset()), "README.md: the default grid's runs"
    entries = re.split(r"^- `(\w+)`", Path("docs/presets.md").read_text(), flags=re.M)[1:]
    checked = {name: claim for name, entry in zip(entries[::2], entries[1::2]) if (claim := stated(entry))}
    assert {"laptop", default_preset()} <= checked.keys()
    for name, claim in checked.items():
        assert claim == measured(name), f"docs/presets.md, `{name}`: the logs say {measured(name)}"


def test_the_report_registry_refuses_a_bad_entry_by_name(tmp_path):
    """config/reports.yaml is validated when it is loaded: a missing or unknown field, and an unknown
    input, need, option or method, names the report and what is wrong."""
    import pytest

    from algos.core.report_registry import load_reports

    good = {"module": "m", "function": "f", "outputs": {"out": {"path": "{results}/x.md"}}, "options": ["preset"],
            "all": True}
    cases = [({k: v for k, v in good.items() if k != "all"}, "missing ['all']"),
             ({**good, "colour": "red"}, "unknown ['colour']"),
             ({**good, "outputs": {"table": {"path": "x"}}}, "outputs.table"),
             ({**good, "outputs": {"out": {"path": "{result}/x"}}}, "unknown placeholder 'result'"),
             ({**good, "reads": ["logs"]}, "reads: unknown inputs ['logs']"),
             ({**good, "needs": ["gpu"]}, "needs: unknown needs ['gpu']"),
             ({**good, "options": ["preset", "algos"]}, "algos needs an algos argument"),
             ({**good, "options": []}, "takes the preset"),
             ({**good, "reads": ["runs"], "options": ["preset", "runs"]}, "options: unknown options ['runs']"),
             ({**good, "arguments": {"algos": ["ours", "nope"]}}, "arguments.algos"),
             ({**good, "marker": "unfinished"}, "marker"),
             ({**good, "rule": False}, "without a rule")]
    for entry, message in cases:
        (tmp_path / "reports.yaml").write_text(yaml.safe_dump({"tiny": entry}))
        with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")) as err:
            load_reports(tmp_path / "reports.yaml")
        assert "'tiny'" in str(err.value)


def test_a_report_writes_and_reads_where_the_workflow_does_unless_told(tmp_path):
    """Without --out or --tables, a report's files are the workflow's for the preset; the rule's
    command passes every option at those defaults; an option the report does not take is refused."""
    import pytest

    from algos.core.report_registry import REPORTS, call_arguments, command_flags

    laptop = call_arguments(REPORTS, "figure1", {"preset": "laptop"})
    assert laptop == {"preset": "laptop", "out": Path("results/laptop/figures/figure1"), "title": laptop["title"],
                      "algos": [a for a in load_preset("laptop")["algos"] if a != "mgail"]}
    assert call_arguments(REPORTS, "figure2", {"algos": ["ours"], "out": tmp_path / "f"})["algos"] == ["ours"]
    assert (command_flags(REPORTS, "paper_tables", "six_tasks")
            == "--preset six_tasks --tables results/six_tasks --out paper_tables.md")
    assert (command_flags(REPORTS, "study", "study")
            == "--preset study --out results/study --figure figures/study_hopper")
    with pytest.raises(ValueError, match="report tables takes no --figure; its options: --out, --preset"):
        call_arguments(REPORTS, "tables", {"figure": tmp_path / "x"})
    # a report the preset does not have is refused with what the preset lacks, before anything is read
    with pytest.raises(ValueError, match="report comparison does not apply to preset six_tasks, which has no "
                                         "compare_with"):
        call_arguments(REPORTS, "comparison", {"preset": "six_tasks"})
    with pytest.raises(ValueError, match="report figure2 does not apply to preset dac, which has no ours in its "
                                         "algos, no mgail in its algos"):
        call_arguments(REPORTS, "figure2", {"preset": "dac"})


def test_a_new_report_is_its_function_and_one_registry_entry(tmp_path, monkeypatch, capsys):
    """docs/adding-a-report.md's example: its module (docs/examples/seed_counts.py, as if copied into
    algos/analysis/) and its entry of the page, added to a copy of the registry, make a report of the
    command line, called with its options, that writes where it was told."""
    import importlib.util
    import re
    import sys

    from algos.cli import main
    from algos.core import report_registry

    spec = importlib.util.spec_from_file_location("algos.analysis.seed_counts", "docs/examples/seed_counts.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    monkeypatch.setitem(sys.modules, "algos.analysis.seed_counts", module)
    block = re.search(r"<!-- merge-into: config/reports.yaml -->\n```yaml\n(.*?)```",
                      Path("docs/adding-a-report.md").read_text(), flags=re.S).group(1)
    registry = {**yaml.safe_load(report_registry.REGISTRY.read_text()), **yaml.safe_load(block)}
    (tmp_path / "reports.yaml").write_text(yaml.safe_dump(registry))
    monkeypatch.setattr(report_registry, "REPORTS", report_registry.load_reports(tmp_path / "reports.yaml"))
    assert main(["report", "seed_counts", "--preset", "laptop", "--out", str(tmp_path / "counts.md")]) == 0
    assert f"[report] wrote {tmp_path / 'counts.md'}" in capsys.readouterr().out
    assert "| hopper | 4 | Ours | 3 | 30,000-30,000 |" in (tmp_path / "counts.md").read_text()
    assert main(["report", "seed_counts", "--algos", "ours", "--out", str(tmp_path / "x.md")]) == 2
    assert "report seed_counts takes no --algos" in capsys.readouterr().err


def test_the_datasets_the_runs_read_are_tabulated_by_their_recorded_hash(tmp_path, monkeypatch):
    """paper_tables.md's table of which dataset each finished run read: one row per task, dataset file
    and recorded demos_sha256, "not recorded" for runs from before the hash was, counted per method."""
    from algos.analysis.reports import datasets_read

    monkeypatch.chdir(tmp_path)
    for seed in (0, 1):
        _log_run(tmp_path, "hopper", "bc", seed, [0.6], every=0)
    _log_run(tmp_path, "hopper", "ours", 0, [0.0, 0.9])
    config = tmp_path / "results" / "six_tasks" / "hopper" / "ds4" / "ours" / "seed0" / "config.yaml"
    config.write_text(yaml.safe_dump({**yaml.safe_load(config.read_text()), "demos_sha256": "ab" * 32}))
    table = datasets_read("six_tasks")
    assert table.to_dict("records") == [
        {"task": "hopper", "dataset": "experts/hopper/demos.npz", "hash": "abababababab", "runs": "Ours: 1"},
        {"task": "hopper", "dataset": "experts/hopper/demos.npz", "hash": "not recorded", "runs": "BC: 2"}]
