"""The shipped experts are consistent with their performance files, and docs/experts.md shows those files."""

from pathlib import Path

import pytest

from algos.analysis.readme import README_TABLE2, experts_markdown
from algos.core.performance import read_performance
from algos.core.tasks import TASKS

REPO = Path(__file__).resolve().parent.parent
SHIPPED = [t for t in TASKS if (REPO / "experts" / t / "performance.json").is_file()]


@pytest.mark.parametrize("task", SHIPPED)
def test_shipped_performance_file_belongs_to_the_shipped_model(task):
    perf = read_performance(REPO / "experts" / task)  # refuses a file computed for other expert files
    assert perf["task"] == task and perf["expert"]["n"] >= 50 and perf["random"]["n"] >= 50
    assert len(perf["expert"]["returns"]) == perf["expert"]["n"]


def test_table2_is_generated_from_the_shipped_experts():
    text = (REPO / "docs" / "experts.md").read_text()
    start, end = README_TABLE2
    block = text.split(start, 1)[1].split(end, 1)[0]
    assert block == "\n" + experts_markdown(REPO / "experts"), "run `python -m algos report readme`"
