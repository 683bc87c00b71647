"""What the shell tests compare between two runs of a study: its results.csv rows without the wall times
(the only column that may differ between two runs that computed the same thing), and the store's failed
cells and duplicate episode rows. Imported by the scripts' inline Python (PYTHONPATH=tests/support)."""
import csv
import sqlite3


def result_rows(path):
    """The rows of a report's results.csv, each without its wall_s."""
    rows = list(csv.DictReader(open(path)))
    for r in rows:
        r.pop("wall_s")
    return rows


def failed_cells(store):
    """(key, reason) of every cell of a results store that is not done."""
    return sqlite3.connect(store).execute("SELECT key, reason FROM cells WHERE status != 'done'").fetchall()


def duplicate_episodes(store):
    """(cell_key, episode, count) of every episode stored more than once."""
    return sqlite3.connect(store).execute(
        "SELECT cell_key, episode, COUNT(*) FROM episodes GROUP BY cell_key, episode HAVING COUNT(*) > 1").fetchall()


def row_differences(a, b, limit=3):
    """The first rows (by position) where two result_rows lists differ, as text for an assertion message."""
    out = [f"row {i}: {x} != {y}" for i, (x, y) in enumerate(zip(a, b)) if x != y][:limit]
    if len(a) != len(b):
        out.append(f"{len(a)} rows against {len(b)}")
    return "; ".join(out)


def assert_same_results(expected_csv, actual_csv, what):
    """Asserts two reports' results.csv hold the same non-empty rows apart from wall times; `what` names
    the run under test in the message, which shows the first differing rows. Returns the row count."""
    a, b = result_rows(expected_csv), result_rows(actual_csv)
    assert a and a == b, f"{what} differs from the reference run: {row_differences(a, b)}"
    return len(b)
