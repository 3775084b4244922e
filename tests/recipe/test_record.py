"""The recipe a render records: absolute paths (filter files too), without the settings of one run."""

from bary_comp.pipeline.inputs import three_inputs
from bary_comp.pipeline.options import RenderOptions
from bary_comp.recipe.record import recorded_recipe


def test_recorded_recipe_is_absolute_and_leaves_out_the_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    opts = RenderOptions(
        frames="1-3",
        jobs=4,
        overwrite=True,
        skip_existing=True,
        ocio="cfg.ocio",
        chain="paper=texture=tex.png",
        missing="hold",
    )
    got = recorded_recipe(three_inputs("T0", "in/T1", "/abs/W", opts), opts, one_file=False)
    assert [s.path for s in got.inputs] == [str(tmp_path / "T0"), str(tmp_path / "in" / "T1"), "/abs/W"]
    assert got.options.chain[0].texture == got.inputs.weights[0].chain[0].texture == str(tmp_path / "tex.png")
    assert got.options.ocio == str(tmp_path / "cfg.ocio")
    run = (got.options.frames, got.options.jobs, got.options.overwrite, got.options.skip_existing)
    assert run == (None, 0, False, False)
    assert got.options.missing == "hold" and got.output is None
    # A video or a single image is the whole output: it keeps its frames.
    assert recorded_recipe(three_inputs("a", "b", "c", opts), opts, one_file=True).options.frames == "1-3"
