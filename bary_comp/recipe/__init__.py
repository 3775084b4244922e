"""Recipes: a whole render (inputs, settings, output) as a TOML file, data only.

``bary-comp render shot.toml`` renders one; every output records the recipe that renders it
again (:mod:`bary_comp.recipe.record`), and ``bary-comp inspect OUTPUT`` reads it back.
"""

from bary_comp.recipe.model import Recipe
from bary_comp.recipe.read import load_recipe, loads_recipe
from bary_comp.recipe.write import recipe_toml, save_recipe

__all__ = ["Recipe", "load_recipe", "loads_recipe", "recipe_toml", "save_recipe"]
