"""The parameter table of the command line: each command's settings are RenderOptions fields,
its values reach RenderOptions as the pipeline takes them, and the arguments tune prints for the
render command give back the settings they were printed from."""

import dataclasses
from pathlib import Path
from types import SimpleNamespace

import pytest
import typer

from bary_comp.cli.app import RENDER, main, render_app
from bary_comp.cli.options import render_options
from bary_comp.cli.tools import INSPECT, PREVIEW, TUNE, _render_args
from bary_comp.pipeline.options import RenderOptions
from bary_comp.settings import BlendSpace, Missing


def parsed(app, argv):
    """The values Typer hands the command for ``argv`` (parsed, not run)."""
    command = typer.main.get_command(app)
    with command.make_context("bary-comp", list(argv)) as ctx:
        return SimpleNamespace(**ctx.params)


@pytest.mark.parametrize("params", [RENDER, INSPECT, PREVIEW, TUNE], ids=["render", "inspect", "preview", "tune"])
def test_every_setting_is_a_render_option(params):
    fields = {f.name for f in dataclasses.fields(RenderOptions)}
    settings = [p.name for p in params if p.setting]
    assert settings and set(settings) <= fields
    assert len({p.name for p in params}) == len(params)


def test_values_reach_render_options_as_plain_values():
    args = parsed(
        render_app,
        ["a", "b", "c", "-o", "o.mp4", "--missing", "hold", "--ocio", "cfg.ocio", "--no-clamp-w", "--jobs", "3"],
    )
    options = render_options(RENDER, args, chain="blur")
    want = RenderOptions(missing="hold", ocio="cfg.ocio", clamp_w=False, jobs=3, chain="blur")
    assert options == want
    assert type(options.missing) is str and type(options.ocio) is str and type(options.blend_space) is str


def test_printed_render_arguments_give_the_same_settings():
    options = RenderOptions(
        missing=Missing.black.value,
        t1_layer="diffuse",
        w_colorspace="Raw",
        ocio=str(Path("x.ocio")),
        blend_space=BlendSpace.display.value,
        clamp_w=False,
        video_start=7,
        fps=25.0,
    )
    printed = _render_args(options)
    assert "--no-clamp-w" in printed and "--video-start" in printed
    again = render_options(RENDER, parsed(render_app, ["a", "b", "c", "-o", "o.mp4", *printed]))
    assert again == options
    assert _render_args(RenderOptions()) == []


def test_first_word_picks_the_tool(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["inspect", "--help"])
    assert exit_.value.code == 0
    assert "Usage: bary-comp inspect" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["filters"])
    assert "shift_deg" in capsys.readouterr().out
