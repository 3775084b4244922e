import pytest

from bary_comp.objects import parse_object_options
from bary_comp.proxy import ProxyOptions, build_proxy
from tests.proxy.helpers import disc, rect, write_masks

H, W = 60, 96


@pytest.fixture
def pond_masks():
    return {
        "ball": disc(H, W, 30, 30, 14),
        "reed": rect(H, W, 60, 6, 66, 45),
        "pond": rect(H, W, -1, 36, W + 1, H + 1),
    }


@pytest.fixture
def pond(tmp_path, pond_masks):
    folder = write_masks(tmp_path / "masks", pond_masks)
    options = ProxyOptions(
        order=("ball", "reed", "pond"),
        objects=parse_object_options(
            ["pond:shape=ground:reflection=0.6:colour=0.8,0.9,1", "reed:motion=sway:amplitude_px=4", "ball:motion=bob"]
        ),
    )
    return build_proxy(folder, options)
