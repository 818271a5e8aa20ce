"""What a run leaves for people to read: the Markdown report of a campaign (`document`
assembles it from the tables of `markdown` and the explanations of `explain`), the
paper's Figures 2, 4 and 5 with the oracle overlaid (`figures`), and the text of one solved
scenario (`reference`)."""

from comparisons.report.document import peer_campaign_section, write_report
from comparisons.report.markdown import (
    FIGURE_CAPTIONS,
    KEY_METRICS_SHOWN,
    REPORT,
    SCATTER,
    figure_section,
    markdown_table,
    percentile_section,
    scatter_worst,
    verdict_section,
    worst_section,
)

__all__ = [
    "FIGURE_CAPTIONS", "KEY_METRICS_SHOWN", "REPORT", "SCATTER", "figure_section",
    "markdown_table", "peer_campaign_section", "percentile_section", "scatter_worst",
    "verdict_section", "worst_section", "write_report",
]
