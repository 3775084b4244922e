"""Recipes: a whole render (inputs, settings, output) as a TOML file, data only.

``bary-comp render shot.toml`` renders one; every output records the recipe that renders it
again (:mod:`compositor.recipe.record`), and ``bary-comp inspect OUTPUT`` reads it back.
"""

from compositor.recipe.model import Recipe
from compositor.recipe.read import load_recipe, loads_recipe
from compositor.recipe.write import recipe_toml, save_recipe

__all__ = ["Recipe", "load_recipe", "loads_recipe", "recipe_toml", "save_recipe"]
