"""Which channels are colour and alpha, for layouts named here (mutants of
bary_comp/io/channels.py that survived the rest of the suite: docs/testing.md)."""

import numpy as np
import pytest

from bary_comp.io.channels import select_channels
from bary_comp.io.probe import read_props
from tests.imagefiles import write_file


# EXR stores channels sorted by name: "A" comes before "depth".
@pytest.mark.parametrize(
    "names, colour, alpha", [(("Z",), (0,), None), (("A", "depth"), (1,), 0), (("A",), (0,), None)]
)
def test_a_lone_channel_is_the_colour(tmp_path, names, colour, alpha):
    pixels = np.zeros((2, 3, len(names)), np.float32)
    path = write_file(tmp_path / "c.exr", pixels, channels=names)
    selection = select_channels(read_props(str(path)), None, label="W")
    assert (selection.colour, selection.alpha) == (colour, alpha)


def test_an_unsupported_layer_lists_only_its_own_channels(tmp_path):
    from bary_comp.errors import InputError

    names = ("R", "G", "B", "motion.U", "motion.V")
    path = write_file(tmp_path / "m.exr", np.zeros((2, 3, len(names)), np.float32), channels=names)
    with pytest.raises(InputError) as caught:
        select_channels(read_props(str(path)), "motion", label="W")
    assert "unsupported channel layout in layer 'motion': motion.U, motion.V;" in str(caught.value)
