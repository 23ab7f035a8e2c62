"""The report registry: which reports exist, the function that writes each, what it writes and reads.

``config/reports.yaml`` has one entry per report; the command line's ``report`` subcommand and the
workflow's report rules (rules/reports.smk) are made from it, so adding a report is its function and
its entry (docs/adding-a-report.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import yaml

from algos.core.config import default_preset, load_preset, report_paths
from algos.core.files import ROOT
from algos.core.registry import METHODS
from algos.core.tasks import TASKS

REGISTRY = ROOT / "config" / "reports.yaml"
FIELDS = ("module", "function", "outputs", "all")
OPTIONAL = ("options", "arguments", "reads", "needs", "marker", "rule")
OUTPUT_OPTIONS = ("out", "figure")  # the command-line options that name a report's outputs
OUTPUT_FIELDS = ("path", "suffixes", "files")
ARGUMENTS = ("algos", "tasks", "title")
# What a rule's inputs may be (rules/reports.smk makes the files of each), besides another report's name.
READS = ("runs", "experts", "claim_sources", "compared_runs", "study_runs", "precision_runs")
# What a preset must have for a report to be one of its own.
NEEDS = {
    "grid": lambda preset: "study" not in preset,
    "study": lambda preset: "study" in preset,
    "study_precision": lambda preset: "precision" in preset.get("study", {}),
    "compare_with": lambda preset: "compare_with" in preset,
    "several_tasks": lambda preset: len(preset["tasks"]) > 1,
}
MARKERS = ("unfinished", "done")


@dataclass(frozen=True)
class Output:
    """One output of a report, named by the command-line option ``option`` (``--out``, ``--figure``)."""

    option: str
    path: str  # for a preset: "{results}", "{figures}", "{paper_tables}" and "{preset}" filled in
    suffixes: tuple[str, ...] = ()  # a path without suffix: its files are <path><suffix>
    files: tuple[str, ...] = ()  # a folder: its files are <path>/<file>

    def files_at(self, path: Path | str) -> list[str]:
        """The files this output writes at ``path`` (the option's value)."""
        if self.suffixes:
            return [f"{path}{suffix}" for suffix in self.suffixes]
        return [f"{path}/{name}" for name in self.files] or [str(path)]

    @property
    def kind(self) -> str:
        """What the option's value is, in words (the command line's help)."""
        if self.suffixes:
            return f"a path without suffix (its {', '.join(self.suffixes)} are written)"
        return f"a folder (its {', '.join(self.files)})" if self.files else "a file"


@dataclass(frozen=True)
class Report:
    name: str  # `python -m algos report <name>`
    module: str
    function: str  # function(**outputs, **options, **arguments) writes the report
    outputs: tuple[Output, ...]
    all: bool  # whether `snakemake all` builds it
    options: tuple[str, ...] = ()  # preset, algos, or a report it reads
    arguments: dict = field(default_factory=dict)  # algos, tasks, title
    reads: tuple[str, ...] = ()  # READS, or reports' names
    needs: tuple[str, ...] = ()  # NEEDS
    marker: str | None = None  # MARKERS
    rule: str | None = None  # the workflow's rule; None: no rule

    def output(self, option: str) -> Output | None:
        return next((o for o in self.outputs if o.option == option), None)

    def paths(self, preset: str) -> dict[str, str]:
        """Each output option -> where the workflow writes it for ``preset``."""
        paper_tables, figures = report_paths(preset)
        folders = {"results": f"results/{preset}", "figures": figures, "paper_tables": paper_tables,
                   "preset": preset}
        return {o.option: o.path.format(**folders) for o in self.outputs}

    def files(self, paths: dict[str, Path | str]) -> list[str]:
        """Every file the report writes at ``paths`` (option -> value), in the outputs' order."""
        return [name for o in self.outputs for name in o.files_at(paths[o.option])]

    def methods(self, preset: dict) -> list[str] | None:
        """The methods it draws for ``preset`` (its ``algos`` argument), or None where it has none."""
        algos = self.arguments.get("algos")
        if isinstance(algos, dict):
            return [a for a in preset["algos"] if a not in algos["all_but"]]
        return algos

    def lacks(self, preset: dict) -> list[str]:
        """What ``preset`` lacks for this report to be one of its own, in words (empty: it has it): what
        ``needs`` names, and every fixed method and task of the report's arguments."""
        algos = self.arguments.get("algos")
        fixed_algos = algos if isinstance(algos, list) else []
        return ([f"no {need}" for need in self.needs if not NEEDS[need](preset)]
                + [f"no {name} in its algos" for name in fixed_algos if name not in preset["algos"]]
                + [f"no {name} in its tasks" for name in self.arguments.get("tasks", []) if name not in preset["tasks"]])

    def of_preset(self, preset: dict) -> bool:
        """Whether ``preset`` has this report (``lacks`` nothing)."""
        return not self.lacks(preset)


def _names(entry: dict, key: str, allowed: list[str], what: str, source: str) -> tuple[str, ...]:
    """``entry[key]`` as a tuple of names, each one of ``allowed``; else refused by name."""
    names = tuple(entry.get(key, ()))
    unknown = sorted(set(names) - set(allowed))
    if unknown:
        raise ValueError(f"{source}: {key}: unknown {what} {unknown}; known: {', '.join(allowed)}")
    return names


def _fields(entry, required, optional, source: str) -> dict:
    """``entry``, a mapping with every ``required`` field and no other than ``optional``; else refused."""
    fields = set(entry) if isinstance(entry, dict) else set()
    missing, unknown = set(required) - fields, fields - set(required) - set(optional)
    if missing or unknown:
        raise ValueError(f"{source} needs the fields {', '.join(required)} (optional: {', '.join(optional)}); "
                         f"missing {sorted(missing)}, unknown {sorted(unknown)}")
    return entry


def _output(option: str, entry, source: str) -> Output:
    where = f"{source}: outputs.{option}"
    if option not in OUTPUT_OPTIONS:
        raise ValueError(f"{where}: an output is named by one of the options {', '.join(OUTPUT_OPTIONS)}")
    entry = _fields(entry, ("path",), ("suffixes", "files"), where)
    if "suffixes" in entry and "files" in entry:
        raise ValueError(f"{where}: suffixes (a path without suffix) or files (a folder), not both")
    try:
        entry["path"].format(results="", figures="", paper_tables="", preset="")
    except (KeyError, IndexError) as err:
        raise ValueError(f"{where}: path {entry['path']!r}: unknown placeholder {err}; known: {{results}}, "
                         "{figures}, {paper_tables}, {preset}") from None
    return Output(option, entry["path"], tuple(entry.get("suffixes", ())), tuple(entry.get("files", ())))


def _arguments(entry: dict, source: str) -> dict:
    arguments = entry.get("arguments", {})
    unknown = sorted(set(arguments) - set(ARGUMENTS)) if isinstance(arguments, dict) else [arguments]
    if unknown:
        raise ValueError(f"{source}: arguments: unknown {unknown}; known: {', '.join(ARGUMENTS)}")
    algos = arguments.get("algos", [])
    named = algos.get("all_but", []) if isinstance(algos, dict) else algos
    if sorted(set(named) - set(METHODS)) or (isinstance(algos, dict) and set(algos) != {"all_but"}):
        raise ValueError(f"{source}: arguments.algos: a list of methods of config/methods.yaml, or "
                         f"{{all_but: [methods]}}; got {algos!r}")
    _names(arguments, "tasks", list(TASKS), "tasks", source)
    return arguments


def _report(name: str, entry, names: list[str], source: str) -> Report:
    where = f"{source}: report {name!r}"
    entry = _fields(entry, FIELDS, OPTIONAL, where)
    outputs = tuple(_output(option, spec, where) for option, spec in (entry["outputs"] or {}).items())
    if not any(o.option == "out" for o in outputs):
        raise ValueError(f"{where}: outputs: needs `out`, its first output")
    reads = _names(entry, "reads", [*READS, *names], "inputs", where)
    options = _names(entry, "options", ["preset", "algos", *(r for r in reads if r in names)], "options", where)
    arguments = _arguments(entry, where)
    if "algos" in options and "algos" not in arguments:
        raise ValueError(f"{where}: options: algos needs an algos argument (its default)")
    if "preset" not in options and any("{" in o.path for o in outputs):
        raise ValueError(f"{where}: options: a report whose paths depend on the preset takes the preset")
    marker = entry.get("marker")
    if (marker is not None and marker not in MARKERS) or (marker == "unfinished" and "runs" not in reads):
        raise ValueError(f"{where}: marker: one of {', '.join(MARKERS)} (unfinished: of a report that reads "
                         f"runs); got {marker!r}")
    rule = entry.get("rule", name)
    if rule is not False and not isinstance(rule, str):
        raise ValueError(f"{where}: rule: the workflow rule's name, or false (none); got {rule!r}")
    if rule is False and entry["all"]:
        raise ValueError(f"{where}: all: a report without a rule (rule: false) is not built by `all`")
    return Report(name, str(entry["module"]), str(entry["function"]), outputs, bool(entry["all"]), options,
                  arguments, reads, _names(entry, "needs", list(NEEDS), "needs", where), marker, rule or None)


def load_reports(path: Path = REGISTRY) -> dict[str, Report]:
    """The registry's reports by name; an entry with missing or unknown fields is refused by name."""
    entries = yaml.safe_load(path.read_text()) or {}
    return {name: _report(name, entry, list(entries), str(path)) for name, entry in entries.items()}


def call_arguments(reports: dict[str, Report], name: str, given: dict[str, object]) -> dict[str, object]:
    """The keyword arguments of report ``name``'s function: ``given`` (the command line's options that
    were set: out, figure, preset, algos, or a read report's name) over their defaults (where the
    workflow writes and reads the files for the preset, the report's methods), and its fixed
    arguments. An option the report does not take is refused by name."""
    report = reports[name]
    takes = [o.option for o in report.outputs] + list(report.options)
    extra = sorted(set(given) - set(takes))
    if extra:
        flags = lambda names: ", ".join(f"--{n}" for n in names) or "none"  # noqa: E731
        raise ValueError(f"report {report.name} takes no {flags(extra)}; its options: {flags(takes)}")
    preset = str(given.get("preset") or default_preset())
    lacks = report.lacks(load_preset(preset)) if "preset" in report.options else []
    if lacks:
        raise ValueError(f"report {report.name} does not apply to preset {preset}, which has {', '.join(lacks)}")
    kwargs = {**report.arguments, **{o: Path(p) for o, p in report.paths(preset).items()}}
    if "preset" in report.options:
        kwargs["preset"] = preset
    if "algos" in report.options:
        kwargs["algos"] = report.methods(load_preset(preset))
    for read in set(report.options) & set(reports):
        kwargs[read] = Path(reports[read].paths(preset)["out"])
    return {**kwargs, **given}


def read_reports(reports: dict[str, Report]) -> list[str]:
    """The reports that another takes as an option (paper_tables: tables), in the registry's order."""
    return [name for name in reports if any(name in r.options for r in reports.values())]


def command_options(reports: dict[str, Report]) -> list[str]:
    """The options of `python -m algos report`: --preset, --algos, the outputs' (--out, --figure), and
    each report's that another reads (--tables)."""
    return ["preset", "algos", *OUTPUT_OPTIONS, *read_reports(reports)]


def command_flags(reports: dict[str, Report], name: str, preset: str) -> str:
    """The options of `python -m algos report <name>` that write the report where the workflow wants
    it for ``preset``: every option it takes, then its outputs', at their defaults."""
    report = reports[name]
    kwargs = call_arguments(reports, name, {"preset": preset})
    shown = lambda value: ",".join(value) if isinstance(value, list) else str(value)  # noqa: E731
    return " ".join(f"--{option} {shown(kwargs[option])}"
                    for option in [*report.options, *(o.option for o in report.outputs)])


REPORTS = load_reports()
