"""``cagekit plot underactuated``: the free-swing and cage-space figures are written as images."""

import matplotlib.image as mpimg
import pytest

from cagekit.cli.main import main


@pytest.mark.parametrize("what", ["swing", "cage"])
def test_plot_underactuated(tmp_path, capsys, what):
    out = tmp_path / f"{what}.png"
    assert main(["plot", "underactuated", what, "builtin:t42", "--out", str(out)]) == 0
    img = mpimg.imread(out)
    assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 200
    assert capsys.readouterr().out.strip() == f"wrote {out}"


def test_cage_needs_a_tendon_hand(tmp_path, capsys):
    assert main(["plot", "underactuated", "cage", "builtin:t42f", "--out", str(tmp_path / "x.png")]) == 2
    assert "tendon hand" in capsys.readouterr().err
