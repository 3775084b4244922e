"""The closed choices are defined once (bary_comp.settings) and the tables that use them agree."""

from bary_comp.io.formats import CONTAINERS
from bary_comp.io.video_write import CODECS
from bary_comp.pipeline.options import RenderOptions
from bary_comp.settings import BlendSpace, CodecName, Missing, one_of


def test_every_codec_has_settings_and_every_container_names_known_codecs():
    assert set(CODECS) == {str(c) for c in CodecName}
    for ext, (default, allowed) in CONTAINERS.items():
        assert default in allowed, ext
        assert set(allowed) <= set(CodecName), ext


def test_members_are_their_values():
    """The Python API takes plain strings: a member equals, prints and hashes as its value."""
    assert Missing.hold == "hold" and str(Missing.hold) == "hold" and f"{BlendSpace.display}" == "display"
    assert "hold" in set(Missing) and "sideways" not in set(Missing)
    assert RenderOptions(missing="hold") == RenderOptions(missing=Missing.hold)


def test_one_of_lists_the_members_for_a_message():
    assert one_of(Missing) == "error, hold or black"
    assert one_of(BlendSpace) == "linear or display"
