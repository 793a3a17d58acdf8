"""What the Python tests share (pytest puts this folder on sys.path)."""


def comparable(summary):
    """A summary without what may differ between two runs of one experiment: wall times, work."""
    for t in summary["tasks"]:
        t.pop("wall_s", None)
        t.pop("work", None)
    summary["totals"].pop("wall_s", None)
    summary["totals"].pop("work", None)
    return summary
