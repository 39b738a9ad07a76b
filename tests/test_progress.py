"""The progress bar of long work: count, rate and ETA on stderr (stdout stays clean for --json)."""

import time

from cagekit.progress import progress_bar, track


def test_bar_shows_count_rate_and_eta_on_stderr(capsys):
    with progress_bar() as bar:
        task = bar.add_task("planar sweep", total=10)
        for _ in range(3):
            time.sleep(0.01)
            bar.advance(task)
    out, err = capsys.readouterr()
    assert out == ""
    assert "planar sweep" in err and "3/10" in err and "/s" in err and "ETA" in err


def test_track_yields_every_item_and_can_be_silenced(capsys):
    assert list(track(range(5), "work", disable=True)) == [0, 1, 2, 3, 4]
    assert capsys.readouterr().err == ""
