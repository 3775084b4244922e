"""The one exception type of the filter library."""

from __future__ import annotations


class FilterError(ValueError):
    """A filter, option, value, chain string or chain file is invalid.

    The message names the filter (and the file, for chain files), the option, the bad value and
    what would be valid, so it can be shown to a user as it is.
    """
